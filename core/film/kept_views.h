#pragma once
// Per-sample buffers kept per view between renders: what lets a material or
// light edit skip the primary rays (the ray tracer keeps each sample's
// nearest hit, radiosity's image its hit and where it lies in the mesh).
// A view is a camera, sample count and tiling over one geometry (by its
// generation, never its address); the Session's quick preview and its
// refinement are two views, so the most recent kKeptViews are kept.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <tuple>
#include <vector>

#include "core/geometry/camera_model.h"
#include "core/scene/scene.h"
#include "core/util/memory_limit.h"
#include "core/util/parallel.h"

namespace illum {

// What a kept view's samples were made from.
struct ViewKey {
  Camera camera;
  int samples = 0;
  int tile_size = 0;
  std::uint64_t geometry = 0;  // SceneGeometry::generation

  bool operator==(const ViewKey& o) const {
    return same_camera(camera, o.camera) && samples == o.samples && tile_size == o.tile_size &&
           geometry == o.geometry;
  }
};

// One buffer per Sample type, each with one element per sample of the view,
// tile by tile in render order (tile t's samples occupy
// [tile_offset[t], tile_offset[t + 1]), pixel by pixel, sample by sample).
// tile_state[t] says what the user stored for tile t (its own bit flags; 0,
// nothing: a new view, or a cancelled render's unfinished tile).
template <class... Sample>
class KeptViews {
 public:
  static constexpr std::size_t kKeptViews = 2;
  static constexpr std::size_t kSampleBytes = (sizeof(Sample) + ...);

  struct View {
    ViewKey key;
    std::vector<std::size_t> tile_offset;
    std::tuple<std::vector<Sample>...> buffers;
    std::vector<std::uint8_t> tile_state;
    // Free for the user: what a later stage's state bits are valid for
    // (radiosity: the mesh generation its locations are in).
    std::uint64_t stamp = 0;

    // Buffer I's samples of tile t.
    template <std::size_t I>
    auto tile(std::size_t t) {
      auto& buffer = std::get<I>(buffers);
      return std::span(buffer).subspan(tile_offset[t], tile_offset[t + 1] - tile_offset[t]);
    }
  };

  // The kept view for `key`, made the most recent; else a new one for
  // `tiles` (every state 0), dropping the least recent beyond kKeptViews;
  // nullptr when its buffers would take more than an eighth of the memory
  // cap (the caller then works in per-tile buffers and keeps nothing).
  View* find_or_add(const ViewKey& key, const std::vector<Tile>& tiles) {
    for (std::size_t i = 0; i < views_.size(); ++i) {
      if (!(views_[i].key == key)) continue;
      std::rotate(views_.begin(), views_.begin() + static_cast<std::ptrdiff_t>(i),
                  views_.begin() + static_cast<std::ptrdiff_t>(i) + 1);
      return &views_.front();
    }
    std::uint64_t samples = 0;
    for (const Tile& t : tiles) samples += tile_samples(t, key.samples);
    if (samples * kSampleBytes > memory_limit_bytes() / 8) return nullptr;
    if (views_.size() >= kKeptViews) views_.pop_back();
    View v;
    v.key = key;
    v.tile_offset.resize(tiles.size() + 1, 0);
    for (std::size_t t = 0; t < tiles.size(); ++t) v.tile_offset[t + 1] = v.tile_offset[t] + tile_samples(tiles[t], key.samples);
    std::apply([&](auto&... buffer) { (buffer.resize(v.tile_offset.back()), ...); }, v.buffers);
    v.tile_state.assign(tiles.size(), 0);
    views_.insert(views_.begin(), std::move(v));
    return &views_.front();
  }

  void clear() { views_.clear(); }
  std::size_t size() const { return views_.size(); }

  // The bytes the kept buffers take.
  std::size_t bytes() const {
    std::size_t total = 0;
    for (const View& v : views_)
      std::apply([&](const auto&... buffer) { ((total += buffer.capacity() * sizeof(buffer[0])), ...); },
                 v.buffers);
    return total;
  }

  static std::size_t tile_samples(const Tile& t, int samples) {
    return static_cast<std::size_t>(t.x1 - t.x0) * static_cast<std::size_t>(t.y1 - t.y0) *
           static_cast<std::size_t>(samples);
  }

 private:
  std::vector<View> views_;  // most recent first
};

}  // namespace illum
