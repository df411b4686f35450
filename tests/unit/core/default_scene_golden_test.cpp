// Golden images of the built-in default scene (what `illum render` draws with
// no scene file), as a regression net over the whole pipeline. The goldens
// are 16-bit linear PNGs in tests/golden/; they were checked by eye, and the
// OpenGL-model variants of the same scene agree with Mesa's fixed-function
// pipeline (tests/opengl). Renders are deterministic, so the tolerance only
// absorbs floating-point differences between compilers and CPUs: at most
// 0.1% of pixels may differ by more than 2/255, and none by more than 8/255.
// On failure a heat map <name>_diff.png is written beside the test binary.
// ILLUM_UPDATE_GOLDEN=1 rewrites the goldens instead of comparing.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/skip_or_fail.h"

#include "core/image/image.h"
#include "core/render/session.h"
#include "core/scene/default_scene.h"

namespace illum {
namespace {

struct GoldenCase {
  const char* name;
  Method method;
  Shading shading;
};

class DefaultSceneGolden : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(DefaultSceneGolden, MatchesTheGoldenImageWithinTolerance) {
  const GoldenCase c = GetParam();
  Scene scene = make_default_scene();
  scene.render.method = c.method;
  scene.render.shading = c.shading;
  Progress progress;
  Image ours = render_scene(scene, {}, progress);

  const std::filesystem::path golden =
      std::filesystem::path(ILLUM_SOURCE_DIR) / "tests" / "golden" / (std::string("default_scene_") + c.name + ".png");
  ImageWriteOptions linear;
  linear.png_encoding = PngEncoding::linear;
  if (std::getenv("ILLUM_UPDATE_GOLDEN")) {
    write_image(golden, ours, linear);
    ILLUM_SKIP_OR_FAIL() << "rewrote " << golden;
  }
  ASSERT_TRUE(std::filesystem::exists(golden)) << golden << " is missing (ILLUM_UPDATE_GOLDEN=1 writes it)";
  const Image expected = read_image(golden);
  ASSERT_EQ(expected.width, ours.width);
  ASSERT_EQ(expected.height, ours.height);

  // 16-bit storage rounds each value to 1/65535: far below the tolerance.
  std::size_t over_small = 0, over_large = 0;
  float worst = 0.0f;
  Image diff(ours.width, ours.height);
  for (std::size_t i = 0; i < ours.pixels.size(); ++i) {
    const glm::vec4 d = glm::abs(ours.pixels[i] - expected.pixels[i]);
    const float m = std::max({d.r, d.g, d.b, d.a});
    worst = std::max(worst, m);
    if (m > 2.0f / 255.0f) ++over_small;
    if (m > 8.0f / 255.0f) ++over_large;
    diff.pixels[i] = glm::vec4(std::min(1.0f, m * 255.0f / 8.0f), m > 2.0f / 255.0f ? 1.0f : 0.0f, 0.0f, 1.0f);
  }
  const bool ok = over_large == 0 && over_small <= ours.pixels.size() / 1000;
  if (!ok) {
    const std::string base = std::string("default_scene_") + c.name;
    write_image(base + "_diff.png", diff);
    write_image(base + "_ours.png", ours, linear);
  }
  EXPECT_TRUE(ok) << c.name << ": " << over_small << " pixels differ by more than 2/255, " << over_large
                  << " by more than 8/255 (worst " << worst * 255.0f << "/255); see " << c.name << "_diff.png";
}

INSTANTIATE_TEST_SUITE_P(Methods, DefaultSceneGolden,
                         ::testing::Values(GoldenCase{"raster_phong", Method::raster, Shading::phong},
                                           GoldenCase{"raster_gouraud", Method::raster, Shading::gouraud},
                                           GoldenCase{"raster_flat", Method::raster, Shading::flat},
                                           GoldenCase{"raytrace", Method::raytrace, Shading::phong}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace illum
