// The tile loop and kept views the ray tracer and radiosity's image share
// (core/film). Expected values are worked by hand here.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <vector>

#include "core/film/kept_views.h"
#include "core/film/tile_loop.h"
#include "core/util/memory_limit.h"

namespace illum {
namespace {

TEST(TileLoop, BoxFilterIsTheMeanOfTheClampedSamples) {
  Image image(2, 1, glm::vec4(-1.0f));
  const Tile tile{0, 0, 2, 1};
  // Pixel 0: (2, 0.5, -1, 1) clamps to (1, 0.5, 0, 1); with (0, 0.25, 1, 0)
  // the mean is (0.5, 0.375, 0.5, 0.5). Pixel 1: two background samples.
  const std::vector<glm::vec4> values{{2.0f, 0.5f, -1.0f, 1.0f}, {0.0f, 0.25f, 1.0f, 0.0f},
                                      {0.2f, 0.2f, 0.2f, 0.0f},  {0.2f, 0.2f, 0.2f, 0.0f}};
  box_filter(tile, 2, values, image);
  EXPECT_EQ(image.at(0, 0), glm::vec4(0.5f, 0.375f, 0.5f, 0.5f));
  EXPECT_EQ(image.at(1, 0), glm::vec4(0.2f, 0.2f, 0.2f, 0.0f));
}

// A value per sample that depends on the pixel and the sample only.
Image render_pattern(int threads, const std::vector<std::size_t>& needed, const std::vector<Tile>& tiles) {
  Image image(37, 21, glm::vec4(-1.0f));
  Progress progress;
  render_tiles(tiles, needed, 3, threads, progress, image, [](std::size_t, const Tile& t, std::span<glm::vec4> v) {
    std::size_t k = 0;
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = t.x0; x < t.x1; ++x)
        for (int s = 0; s < 3; ++s, ++k) v[k] = glm::vec4(0.01f * x + 0.1f * s, 0.02f * y, 0.3f, s == 1 ? 0.0f : 1.0f);
    return true;
  });
  return image;
}

TEST(TileLoop, WritesOnlyTheNeededTilesAndTheSameImageForAnyThreadCount) {
  const std::vector<Tile> tiles = make_tiles(37, 21, 8);
  std::vector<std::size_t> all(tiles.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  const Image one = render_pattern(1, all, tiles), two = render_pattern(2, all, tiles);
  EXPECT_EQ(one.pixels, two.pixels);
  const float third = 1.0f / 3.0f;
  EXPECT_EQ(one.at(5, 3), glm::vec4((0.05f + (0.05f + 0.1f) + (0.05f + 0.2f)) * third, (0.06f * 3.0f) * third,
                                    (0.3f + 0.3f + 0.3f) * third, 2.0f * third));
  const Image part = render_pattern(2, {1}, tiles);
  for (int y = 0; y < 21; ++y)
    for (int x = 0; x < 37; ++x) {
      const bool inside = x >= tiles[1].x0 && x < tiles[1].x1 && y >= tiles[1].y0 && y < tiles[1].y1;
      if (inside)
        EXPECT_EQ(part.at(x, y), one.at(x, y)) << x << "," << y;
      else
        EXPECT_EQ(part.at(x, y), glm::vec4(-1.0f)) << x << "," << y;
    }
}

TEST(TileLoop, AStoppedTileIsLeftUnset) {
  const std::vector<Tile> tiles = make_tiles(16, 8, 8);
  Image image(16, 8, glm::vec4(-1.0f));
  Progress progress;
  render_tiles(tiles, {0, 1}, 1, 1, progress, image, [](std::size_t index, const Tile&, std::span<glm::vec4> v) {
    for (glm::vec4& x : v) x = glm::vec4(0.5f);
    return index == 0;
  });
  EXPECT_EQ(image.at(0, 0), glm::vec4(0.5f));
  EXPECT_EQ(image.at(15, 7), glm::vec4(-1.0f));
}

ViewKey key_for(std::uint64_t geometry, int width = 64) {
  ViewKey k;
  k.camera.width = width;
  k.camera.height = 32;
  k.samples = 4;
  k.tile_size = 16;
  k.geometry = geometry;
  return k;
}

TEST(KeptViews, AViewIsFoundByItsKeyAndTheTwoMostRecentAreKept) {
  KeptViews<std::uint32_t, float> views;
  const ViewKey full = key_for(7), quick = key_for(7, 16);
  const std::vector<Tile> tiles = make_tiles(64, 32, 16);
  auto* v = views.find_or_add(full, tiles);
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->tile_offset.back(), 64u * 32u * 4u);
  EXPECT_EQ(v->tile<0>(1).size(), 16u * 16u * 4u);
  EXPECT_EQ(v->tile<1>(7).size(), 16u * 16u * 4u);
  v->tile<0>(2)[3] = 42;
  v->tile_state[2] = 1;
  views.find_or_add(quick, make_tiles(16, 32, 16));
  v = views.find_or_add(full, tiles);
  EXPECT_EQ(v->tile_state[2], 1);
  EXPECT_EQ(v->tile<0>(2)[3], 42u);
  // A third view drops the least recent (the quick one), never the one in use.
  views.find_or_add(key_for(7, 32), make_tiles(32, 32, 16));
  EXPECT_EQ(views.size(), 2u);
  EXPECT_EQ(views.find_or_add(full, tiles)->tile_state[2], 1);
  EXPECT_EQ(views.find_or_add(quick, make_tiles(16, 32, 16))->tile_state[0], 0);
}

TEST(KeptViews, AnotherGeometryGenerationOrCameraMisses) {
  KeptViews<std::uint8_t> views;
  const std::vector<Tile> tiles = make_tiles(64, 32, 16);
  views.find_or_add(key_for(7), tiles)->tile_state[0] = 1;
  EXPECT_EQ(views.find_or_add(key_for(8), tiles)->tile_state[0], 0);
  ViewKey moved = key_for(7);
  moved.camera.world_from_camera[3][0] = 0.5f;
  EXPECT_EQ(views.find_or_add(moved, tiles)->tile_state[0], 0);
  ViewKey clipped = key_for(7);
  clipped.camera.near = 0.5f;
  EXPECT_FALSE(clipped == key_for(7)) << "the one camera equality compares every field";
}

TEST(KeptViews, BuffersBeyondAnEighthOfTheMemoryCapAreNotKept) {
  const std::uint64_t saved = memory_limit_bytes();
  KeptViews<std::uint64_t> views;
  const std::vector<Tile> tiles = make_tiles(64, 32, 16);
  set_memory_limit_bytes(64ull * 32 * 4 * 8 * 8 - 1);
  EXPECT_EQ(views.find_or_add(key_for(1), tiles), nullptr);
  set_memory_limit_bytes(64ull * 32 * 4 * 8 * 8);
  EXPECT_NE(views.find_or_add(key_for(1), tiles), nullptr);
  set_memory_limit_bytes(saved);
}

}  // namespace
}  // namespace illum
