// Issue 14, Must show "texture filtering": a checkerboard floor receding to
// the horizon is not aliased. A render at the user's defaults (one sample
// per pixel; Gouraud, the default, and Phong shading) is held against a
// supersampled render of the same scene: the same view at 8 x 8 times the
// pixels, box-filtered down, so each pixel is the mean of 64 nearly point
// sampled lookups across it (the reference: an average over the pixel that
// owes nothing to the footprint code under test). The mean difference must
// stay under 1/255. The same high-resolution render taken one sample per
// pixel (what point sampling without a footprint gives) must fail that bound
// by far, which shows the bound would catch aliasing.
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "core/geometry/scene_geometry.h"
#include "core/image/image.h"
#include "core/raster/raster_renderer.h"
#include "tests/support/checker_floor_scene.h"

namespace illum {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 240, kHeight = 135, kFactor = 8;

Image render(const Scene& s) {
  RasterRenderer renderer;
  Progress progress;
  return renderer.render(s, build_scene_geometry(s, s.render.normal_weighting), progress);
}

// The mean over RGB of |a - b|.
double mean_difference(const Image& a, const Image& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) sum += std::fabs(a.pixels[i][c] - b.pixels[i][c]);
  return sum / (3.0 * static_cast<double>(a.pixels.size()));
}

class TextureFiltering : public ::testing::TestWithParam<Shading> {
 protected:
  void SetUp() override {
    texture_ = fs::temp_directory_path() / ("illum_checker_" + std::to_string(::getpid()) + "_" +
                                            std::to_string(static_cast<int>(GetParam())) + ".png");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove(texture_, ec);
  }
  fs::path texture_;
};

TEST_P(TextureFiltering, CheckerboardToTheHorizonMatchesASupersampledRender) {
  const Image filtered = render(checker_floor_scene(texture_, kWidth, kHeight, GetParam()));
  const Image fine = render(checker_floor_scene(texture_, kWidth * kFactor, kHeight * kFactor, GetParam()));
  Image reference(kWidth, kHeight), point_sampled(kWidth, kHeight);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      glm::vec4 sum(0.0f);
      for (int j = 0; j < kFactor; ++j)
        for (int i = 0; i < kFactor; ++i) sum += fine.at(x * kFactor + i, y * kFactor + j);
      reference.at(x, y) = sum / static_cast<float>(kFactor * kFactor);
      point_sampled.at(x, y) = fine.at(x * kFactor + kFactor / 2, y * kFactor + kFactor / 2);
    }
  const double filtered_error = mean_difference(filtered, reference);
  const double aliased_error = mean_difference(point_sampled, reference);
  RecordProperty("mean_difference_255", std::to_string(filtered_error * 255.0));
  RecordProperty("point_sampled_mean_difference_255", std::to_string(aliased_error * 255.0));
  std::printf("mean difference from the supersampled render: filtered %.3f/255, point sampled %.3f/255\n",
              filtered_error * 255.0, aliased_error * 255.0);
  if (const char* dump = std::getenv("ILLUM_TEXTURE_TEST_DUMP")) {
    write_image(fs::path(dump) / "filtered.png", filtered);
    write_image(fs::path(dump) / "reference.png", reference);
    write_image(fs::path(dump) / "point_sampled.png", point_sampled);
  }
  EXPECT_LT(filtered_error, 1.0 / 255.0);
  EXPECT_GT(aliased_error, 3.0 / 255.0);
}

INSTANTIATE_TEST_SUITE_P(Shadings, TextureFiltering, ::testing::Values(Shading::gouraud, Shading::phong),
                         [](const auto& info) { return std::string(shading_name(info.param)); });

}  // namespace
}  // namespace illum
