#pragma once
// The visibility stage of the z-buffer method: transforms the world-space
// triangles with the camera's clip_from_camera * camera_from_world (an
// instance's vertices placed from its shared mesh first, RasterGeometry),
// clips them in homogeneous clip space, and resolves the nearest triangle per
// sample into a VisibilityBuffer. Shading is a separate pass
// (raster_renderer.cpp).
//
// Conventions (the scene format's camera): pixel (0,0) is the top-left one and
// sample (i, j) of pixel (x, y) sits at (x + (i + 0.5)/nx, y + (j + 0.5)/ny)
// (SampleGrid), i.e. at the centre of sample (x*nx + i, y*ny + j) of the
// supersampled image.
//
// Quality guarantees:
//  - Screen positions are snapped to fixed point with `subpixel_bits` bits
//    and edge functions are evaluated exactly in int64, with the top-left fill
//    rule (Direct3D 10 / OpenGL "point sampling" convention): a sample on an
//    edge shared by two triangles is covered by exactly one of them.
//  - Triangles are clipped against the near and far planes (so one crossing
//    the eye plane renders correctly) and against a guard band that keeps the
//    fixed-point coordinates within +-2^20 samples (no overflow). Clipped
//    pieces keep barycentrics of the original triangle.
//  - Depth ties keep the earlier triangle (triangles are resolved in index
//    order within each tile), and the output is bit-identical for any thread
//    count.
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "core/geometry/scene_geometry.h"
#include "core/raster/raster_geometry.h"
#include "core/raster/scratch_array.h"
#include "core/raster/visibility_buffer.h"
#include "core/scene/scene.h"
#include "core/util/parallel.h"

namespace illum {

class Rasterizer {
 public:
  static constexpr int subpixel_bits = 8;
  // Largest supersampled image side (samples): with the guard band at twice
  // this, coordinates fit in 29 bits and edge-function products in int64.
  static constexpr int max_sample_extent = 1 << 19;

  // Fills `out` (reset to camera.width x camera.height x samples) with the
  // nearest triangle of `geometry` per sample. Runs in tiles on `threads`
  // workers (0 = all cores); cancellation via `progress` (Status::cancelled).
  // Throws Error(invalid_argument) for a bad resolution, sample count or
  // vertex index, Error(out_of_memory) over the memory cap.
  // Triangle indices in `out` are those of geometry.flattened() (the
  // geometry's own without instances).
  void rasterize(const Camera& camera, int samples, const SceneGeometry& geometry, int threads, Progress& progress,
                 VisibilityBuffer& out);
  void rasterize(const Camera& camera, int samples, const RasterGeometry& geometry, int threads, Progress& progress,
                 VisibilityBuffer& out);

  // Test hook: like rasterize, but also counts per sample (indexed like
  // out.index) every triangle piece whose coverage test passes, ignoring
  // depth. Watertightness means every count is 0 or 1 on a flat mesh.
  void rasterize_counting(const Camera& camera, int samples, const SceneGeometry& geometry, int threads,
                          Progress& progress, VisibilityBuffer& out, std::vector<std::uint32_t>& counts);

  // A vertex snapped to the sample grid (fixed point, subpixel_bits).
  struct ScreenVertex {
    std::int32_t x, y;
    float z;      // NDC depth
    float inv_w;  // 1 / clip w
  };
  // A piece of a triangle that needed clipping, in screen space, with the
  // barycentrics (of original vertices 1 and 2) at each of its corners.
  struct ClippedTriangle {
    ScreenVertex v[3];
    float b1[3], b2[3];
    std::uint32_t triangle;
  };
  struct BinRef {
    std::uint32_t tile;
    std::uint32_t entry;  // triangle index, or clipped_flag | index into clipped_
  };

 private:
  void run(const Camera& camera, int samples, const RasterGeometry& geometry, int threads, Progress& progress,
           VisibilityBuffer& out, std::vector<std::uint32_t>* counts);
  // One run's inputs and layout (defined in rasterizer.cpp), and its stages
  // in order: each a parallel pass over the scratch below.
  struct Pass;
  void vertex_stage(const Pass& pass);
  void bin_triangles(Pass& pass);
  void prefix_sums(Pass& pass);
  void scan_convert(const Pass& pass);

  // Scratch kept between calls so a re-render does not reallocate.
  ScratchArray<ScreenVertex> vertices_;
  ScratchArray<std::uint8_t> outcodes_;
  struct Chunk {
    std::vector<BinRef> refs;
    std::vector<ClippedTriangle> clipped;
  };
  std::vector<Chunk> chunks_;
  std::vector<std::uint32_t> chunk_tile_offsets_;  // chunks x tiles
  std::vector<std::uint32_t> tile_begin_;          // tiles + 1
  ScratchArray<std::uint32_t> bins_;
  std::vector<ClippedTriangle> clipped_;
};

}  // namespace illum
