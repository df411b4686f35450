#include "core/film/tile_loop.h"

namespace illum {

void box_filter(const Tile& tile, int samples, std::span<const glm::vec4> values, Image& image) {
  // Multiplying by the reciprocal (not dividing) is what the ray tracer's
  // images have always been made with: its byte-exact references stay valid.
  const float inv = 1.0f / static_cast<float>(samples);
  std::size_t k = 0;
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x) {
      glm::vec4 sum(0.0f);
      for (int s = 0; s < samples; ++s, ++k) sum += glm::clamp(values[k], glm::vec4(0.0f), glm::vec4(1.0f));
      image.at(x, y) = sum * inv;
    }
}

}  // namespace illum
