#pragma once
// The rasterizer's output: per sample, the nearest triangle and where on it
// the sample lies. The shading pass reads only this (and the geometry), so a
// material or light edit re-shades without rasterizing again.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/geometry/sample_grid.h"
#include "core/raster/scratch_array.h"
#include "core/util/parallel.h"

namespace illum {

// Marks a sample no triangle covers.
inline constexpr std::uint32_t no_triangle = 0xffffffffu;

struct VisibilitySample {
  float depth;             // NDC z in [-1, 1] (OpenGL convention: near = -1); +inf where uncovered
  std::uint32_t triangle;  // index into SceneGeometry::flattened().triangles (RasterGeometry), or no_triangle
  // Perspective-correct barycentric weights of the triangle's 2nd and 3rd
  // vertices (the 1st is 1 - b1 - b2), with respect to the ORIGINAL triangle
  // even when clipping split it.
  float b1, b2;
};

// Samples stored tile by tile (each tile of `tile_size` x `tile_size` pixels
// is one contiguous block), so one parallel task owns one block.
class VisibilityBuffer {
 public:
  static constexpr int tile_size = 32;  // pixels; small enough that a tile is well under 100 ms

  // Resizes for a width x height image with `samples` per pixel (checks the
  // memory cap first: Status::out_of_memory). Contents are indeterminate
  // until the rasterizer fills them; samples past the image's right and
  // bottom edges in border tiles are never written.
  void reset(int width, int height, int samples);
  bool empty() const { return samples_.empty(); }

  int width() const { return width_; }
  int height() const { return height_; }
  const SampleGrid& grid() const { return grid_; }
  int sample_width() const { return width_ * grid_.nx; }
  int sample_height() const { return height_ * grid_.ny; }

  int tiles_x() const { return tiles_x_; }
  int tiles_y() const { return tiles_y_; }
  int tile_count() const { return tiles_x_ * tiles_y_; }
  // Pixel rectangle of tile t (row by row, as make_tiles).
  Tile pixel_tile(int t) const;
  // Sample-space size of a full tile, and of one tile's block.
  int tile_sample_width() const { return tile_size * grid_.nx; }
  int tile_sample_height() const { return tile_size * grid_.ny; }
  std::size_t tile_capacity() const {
    return static_cast<std::size_t>(tile_sample_width()) * static_cast<std::size_t>(tile_sample_height());
  }

  // Index of sample-space position (sx, sy): sample (i, j) of pixel (x, y)
  // is at (x * nx + i, y * ny + j).
  std::size_t index(int sx, int sy) const {
    const int tw = tile_sample_width(), th = tile_sample_height();
    const int tx = sx / tw, ty = sy / th;
    return (static_cast<std::size_t>(ty) * tiles_x_ + tx) * tile_capacity() +
           static_cast<std::size_t>(sy - ty * th) * tw + (sx - tx * tw);
  }
  const VisibilitySample& at(int sx, int sy) const { return samples_[index(sx, sy)]; }
  VisibilitySample* data() { return samples_.data(); }
  const VisibilitySample* data() const { return samples_.data(); }
  std::size_t size() const { return samples_.size(); }

 private:
  int width_ = 0, height_ = 0, tiles_x_ = 0, tiles_y_ = 0;
  SampleGrid grid_{1};
  ScratchArray<VisibilitySample> samples_;
};

}  // namespace illum
