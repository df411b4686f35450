// `illum compare --pass` (issue 15): one render pass of ours against POV-Ray
// 3.7 rendering the scene with every other term switched off in the SDL,
// at the default exact limits, on the reference scenes; and the passes
// POV-Ray cannot draw alone refused with the pass and the reason.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/image/image.h"
#include "core/render/session.h"
#include "core/scene/scene_io.h"
#include "core/util/error.h"
#include "povray_compare/comparison.h"
#include "povray_compare/sdl_writer.h"

namespace illum {
namespace {

namespace fs = std::filesystem;

fs::path scene_path(const std::string& name) { return fs::path(ILLUM_SOURCE_DIR) / "tests/scenes" / (name + ".json"); }

fs::path out_dir(const std::string& name) {
  return fs::temp_directory_path() / ("illum_pass_compare_" + std::to_string(::getpid())) / name;
}

float brightest(const fs::path& png) {
  const Image image = read_image(png);
  float m = 0.0f;
  for (const glm::vec4& p : image.pixels) m = std::max({m, p.r, p.g, p.b});
  return m;
}

// Compares `pass` of the scene at the default exact limits; the pass must
// show something (a comparison of two black images proves nothing): its
// brightest pixel above 5/255, the hard limit.
void expect_exact(const std::string& scene, Pass pass, const RenderOverrides& overrides = {}) {
  SCOPED_TRACE(scene + " " + pass_name(pass));
  pov::CompareOptions options;
  options.pass = pass;
  options.overrides = overrides;
  const fs::path dir = out_dir(scene + "_" + pass_name(pass));
  const pov::ComparisonResult r = pov::compare_scene(scene_path(scene), dir, options);
  EXPECT_EQ(r.pass, pass_name(pass));
  EXPECT_TRUE(r.approximations.empty());
  EXPECT_TRUE(r.verdict.pass) << 100.0 * r.metrics.fraction_over_1 << " % over 1/255, " << r.metrics.over_5
                              << " over 5/255, max " << 255.0 * r.metrics.max_diff << "/255";
  EXPECT_EQ(r.metrics.over_5, 0u);
  std::printf("%s %s: %.4f %% over 1/255, %zu over 5/255, max %.3f/255\n", scene.c_str(), pass_name(pass),
              100.0 * r.metrics.fraction_over_1, r.metrics.over_5, 255.0 * r.metrics.max_diff);
  EXPECT_GT(brightest(dir / "ours_linear.png"), 0.02f);
  EXPECT_GT(brightest(dir / "povray_linear.png"), 0.02f);
}

TEST(PassCompare, RayTracedPhongPassesMatchPovRay) {
  for (Pass pass : {Pass::diffuse, Pass::specular, Pass::ambient, Pass::background})
    expect_exact("raytrace_phong_shadows", pass);
}

TEST(PassCompare, RayTracedOpenGlSpotPassesMatchPovRay) {
  for (Pass pass : {Pass::diffuse, Pass::specular, Pass::ambient}) expect_exact("raytrace_opengl_spot", pass);
}

TEST(PassCompare, MirrorSceneDiffuseMatchesPovRayWithoutItsReflections) {
  expect_exact("raytrace_mirror", Pass::diffuse);
}

TEST(PassCompare, RasterPhongShadingPassesMatchPovRay) {
  // raster_opengl_flat's lamp has emission; Phong shading lights per pixel.
  RenderOverrides phong;
  phong.shading = Shading::phong;
  for (Pass pass : {Pass::emission, Pass::diffuse, Pass::ambient}) expect_exact("raster_opengl_flat", pass, phong);
  expect_exact("raster_phong_phong", Pass::specular);
}

// The SDL of a pass: only its term is left in the finishes.
TEST(PassCompare, ExportSwitchesOffEveryOtherTerm) {
  const Scene scene = read_scene_file(scene_path("raytrace_mirror"));
  Session session(scene);
  pov::ExportOptions options;
  options.only = Pass::diffuse;
  const std::string diffuse = pov::export_scene(scene, session.geometry(), options).sdl;
  EXPECT_NE(diffuse.find("finish { ambient 0 diffuse 1 }"), std::string::npos);
  EXPECT_EQ(diffuse.find(" phong_size"), std::string::npos);
  EXPECT_EQ(diffuse.find("reflection"), std::string::npos);
  EXPECT_NE(diffuse.find("background { rgb <0, 0, 0> }"), std::string::npos);
  EXPECT_NE(diffuse.find("ambient_light rgb <0, 0, 0>"), std::string::npos);
  options.only = Pass::specular;
  const std::string specular = pov::export_scene(scene, session.geometry(), options).sdl;
  EXPECT_NE(specular.find("finish { ambient 0 diffuse 0 phong "), std::string::npos);
  EXPECT_EQ(specular.find("diffuse 1"), std::string::npos);
  // The whole image keeps them all.
  const std::string whole = pov::export_scene(scene, session.geometry(), {}).sdl;
  EXPECT_NE(whole.find("ambient 1 diffuse 1"), std::string::npos);
  EXPECT_NE(whole.find("reflection"), std::string::npos);
}

std::string refusal(const std::string& scene_name, Pass pass, const RenderOverrides& overrides = {}) {
  Session session(read_scene_file(scene_path(scene_name)));
  session.adopt_overrides(overrides);
  try {
    pov::check_isolable(session.scene(), pass);
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::unsupported);
    return e.what();
  }
  return "";
}

TEST(PassCompare, RefusesWhatPovRayCannotDrawAloneNamingThePassAndWhy) {
  EXPECT_NE(refusal("raytrace_mirror", Pass::reflection).find("the reflection pass alone: a POV-Ray finish holds"),
            std::string::npos);
  EXPECT_NE(refusal("raytrace_glass", Pass::transmission).find("the transmission pass"), std::string::npos);
  EXPECT_NE(refusal("raytrace_mirror", Pass::depth).find("the depth pass alone: POV-Ray renders colours only"),
            std::string::npos);
  EXPECT_NE(refusal("cornell_box", Pass::direct).find("it is radiosity's"), std::string::npos);
  EXPECT_NE(refusal("cornell_box", Pass::emission).find("POV-Ray's radiosity"), std::string::npos);
  EXPECT_NE(refusal("raster_phong_gouraud", Pass::diffuse).find("--shading phong"), std::string::npos);
  // A glass's shadow: refused for diffuse, not for ambient (no shadows).
  EXPECT_NE(refusal("raytrace_glass", Pass::diffuse).find("materials[2]"), std::string::npos);
  EXPECT_EQ(refusal("raytrace_glass", Pass::ambient), "");
  // A pass the method does not make (the rasterizer has no reflection).
  RenderOverrides phong;
  phong.shading = Shading::phong;
  EXPECT_NE(refusal("raster_phong_gouraud", Pass::reflection, phong).find("the reflection pass alone"),
            std::string::npos);
  RenderOverrides raster = phong;
  raster.method = Method::raster;
  EXPECT_NE(refusal("raytrace_phong_shadows", Pass::transmission, raster).find("transmission"), std::string::npos);
}

}  // namespace
}  // namespace illum
