#pragma once
// One image rendered tile by tile, the loop the ray tracer and radiosity's
// image share (pbrt-v4's ImageTileIntegrator is the model): the tiles a
// render needs (a render region's, or all) run in parallel through
// parallel_for; each task computes one value per sample of its tile and the
// one box filter below turns them into its pixels. Every pixel is written by
// one task from its own samples summed in order, so the image is
// bit-identical for any thread count.
#include <cstddef>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "core/image/image.h"
#include "core/util/parallel.h"

namespace illum {

// The box filter: pixel (x, y) of `tile` is the mean of its `samples`
// values (values[((y - y0) * tile width + x - x0) * samples + s]), each
// clamped to [0, 1] first, as a display clamps a sample. Alpha is the
// value's w: 1 where the sample saw a surface, 0 on background.
void box_filter(const Tile& tile, int samples, std::span<const glm::vec4> values, Image& image);

// Runs shade_tile(index, tile, values) for tiles[needed[n]], n in parallel,
// `values` holding one slot per sample of the tile (pixel by pixel, sample
// by sample, as tile_primary_rays orders them); shade_tile fills them and
// returns true, or returns false when it stopped early (cancelled), and the
// tile is then left unset. Pixels of tiles not needed are not written.
// Throws Error(Status::cancelled) as parallel_for does.
template <class ShadeTile>
void render_tiles(const std::vector<Tile>& tiles, const std::vector<std::size_t>& needed, int samples, int threads,
                  Progress& progress, Image& image, ShadeTile&& shade_tile) {
  parallel_for(needed.size(), threads, progress, [&](std::size_t n) {
    const std::size_t index = needed[n];
    const Tile& tile = tiles[index];
    std::vector<glm::vec4> values(static_cast<std::size_t>(tile.x1 - tile.x0) *
                                  static_cast<std::size_t>(tile.y1 - tile.y0) * static_cast<std::size_t>(samples));
    if (!shade_tile(index, tile, std::span<glm::vec4>(values))) return;
    box_filter(tile, samples, values, image);
  });
}

}  // namespace illum
