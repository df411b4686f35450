// The comparison's pieces on images and files made here: the silhouette
// mask, the metrics, the thresholds and their verdict, the report's escaping,
// and `illum pov`'s export of a reference scene rendered by POV-Ray.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <set>
#include <variant>

#include "core/scene/scene_io.h"
#include "core/util/error.h"
#include "povray_compare/comparison.h"
#include "povray_compare/image_compare.h"
#include "povray_compare/pov_runner.h"
#include "povray_compare/report_writer.h"
#include "povray_compare/thresholds.h"

namespace illum {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("illum_compare_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

fs::path write_file(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(SilhouetteMask, MarksNeighbourhoodsOfCoverageAndIdChanges) {
  // 8x6: ours covers columns 0..3 (alpha 1), the id pass has two objects
  // split at row 3 inside the covered part.
  Image ours(8, 6), id(8, 6);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x) {
      ours.at(x, y) = glm::vec4(0.5f, 0.5f, 0.5f, x < 4 ? 1.0f : 0.0f);
      id.at(x, y) = x < 4 ? (y < 3 ? glm::vec4(1, 0, 0, 1) : glm::vec4(0, 1, 0, 1)) : glm::vec4(0, 0, 0, 1);
    }
  const std::vector<std::uint8_t> mask = pov::silhouette_mask(ours, id);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x) {
      const bool coverage_edge = x == 3 || x == 4;
      const bool id_edge = x <= 4 && (y == 2 || y == 3);
      EXPECT_EQ(mask[y * 8 + x], coverage_edge || id_edge ? 1 : 0) << x << "," << y;
    }
}

TEST(CompareImages, CountsDifferencesAwayFromTheMask) {
  Image a(10, 10, glm::vec4(0.5f, 0.5f, 0.5f, 1.0f)), b = a;
  b.at(1, 1).r += 0.5f / 255.0f;   // below 1/255
  b.at(2, 2).g += 2.0f / 255.0f;   // over 1/255
  b.at(3, 3).b -= 6.0f / 255.0f;   // over 5/255
  b.at(9, 9).r += 50.0f / 255.0f;  // masked
  std::vector<std::uint8_t> mask(100, 0);
  mask[99] = 1;
  const pov::ComparisonMetrics m = pov::compare_images(a, b, mask, 1.0 / 255.0, 5.0 / 255.0);
  EXPECT_EQ(m.pixels, 100u);
  EXPECT_EQ(m.silhouette_pixels, 1u);
  EXPECT_EQ(m.compared_pixels, 99u);
  EXPECT_EQ(m.over_1, 2u);
  EXPECT_EQ(m.over_5, 1u);
  EXPECT_EQ(m.over_hard_limit, 1u);
  EXPECT_NEAR(m.fraction_over_1, 2.0 / 99.0, 1e-12);
  EXPECT_NEAR(m.max_diff, 6.0 / 255.0, 1e-6);
  EXPECT_EQ(m.max_x, 3);
  EXPECT_EQ(m.max_y, 3);
  EXPECT_NEAR(m.mean_abs_diff, (0.5 + 2.0 + 6.0) / 255.0 / 99.0, 1e-7);
  EXPECT_EQ(m.all_over_1, 3u);  // the masked pixel counts in the whole-image figures
  EXPECT_EQ(m.all_over_5, 2u);
  EXPECT_NEAR(m.all_max_error, 50.0 / 255.0, 1e-6);
  // OpenImageIO's mean over the 300 RGB values.
  EXPECT_NEAR(m.all_mean_error, (0.5 + 2.0 + 6.0 + 50.0) / 255.0 / 300.0, 1e-6);
}

TEST(CompareImages, BoxDownsampleAveragesBlocks) {
  Image big(4, 2);
  for (int x = 0; x < 4; ++x) big.at(x, 0) = big.at(x, 1) = glm::vec4(static_cast<float>(x), 0, 0, 1);
  const Image small = pov::box_downsample(big, 2, 2);
  ASSERT_EQ(small.width, 2);
  ASSERT_EQ(small.height, 1);
  EXPECT_FLOAT_EQ(small.at(0, 0).r, 0.5f);
  EXPECT_FLOAT_EQ(small.at(1, 0).r, 2.5f);
}

TEST(Thresholds, SceneEntriesOverrideTheDefault) {
  const fs::path dir = fresh_dir("thresholds");
  const fs::path file = write_file(dir / "t.json", R"({
    "default": {"tolerance_255": 1, "max_fraction_over_tolerance": 0.001},
    "scenes": {"room": {"kind": "approximate", "tolerance_255": 10, "hard_limit_255": 20, "max_mean_abs_diff": 0.02, "why": "radiosity"}}})");
  const pov::Thresholds d = pov::read_thresholds(file, "other");
  EXPECT_EQ(d.kind, "exact");
  EXPECT_EQ(d.tolerance_255, 1.0);
  EXPECT_FALSE(d.max_mean_abs_diff);
  const pov::Thresholds r = pov::read_thresholds(file, "room");
  EXPECT_EQ(r.kind, "approximate");
  EXPECT_EQ(r.tolerance_255, 10.0);
  EXPECT_EQ(r.max_fraction_over_tolerance, 0.001);
  ASSERT_TRUE(r.max_mean_abs_diff);
  EXPECT_EQ(*r.max_mean_abs_diff, 0.02);
}

TEST(Thresholds, BadFilesNameThePlace) {
  const fs::path dir = fresh_dir("bad_thresholds");
  const fs::path file = write_file(dir / "t.json", R"({"scenes": {"room": {"tolerance": 3}}})");
  try {
    pov::read_thresholds(file, "room");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::parse_error);
    EXPECT_THAT(e.what(), ::testing::HasSubstr("scenes.room.tolerance: unknown key"));
  }
  write_file(file, R"({"default": {"max_fraction_over_tolerance": 2}})");
  EXPECT_THROW(pov::read_thresholds(file, "x"), Error);
  EXPECT_THROW(pov::read_thresholds(dir / "missing.json", "x"), Error);
}

TEST(Thresholds, VerdictFailsOnEachLimit) {
  pov::Thresholds t;  // exact: 0.1% over 1/255, none over 5/255, no approximations
  pov::ComparisonMetrics m;
  m.fraction_over_tolerance = 0.0005;
  m.over_hard_limit = 0;
  EXPECT_TRUE(pov::judge(m, t, 0).pass);
  EXPECT_FALSE(pov::judge(m, t, 1).pass);  // an approximated export is not exact
  m.fraction_over_tolerance = 0.002;
  EXPECT_FALSE(pov::judge(m, t, 0).pass);
  m.fraction_over_tolerance = 0.0;
  m.over_hard_limit = 1;
  const pov::Verdict v = pov::judge(m, t, 0);
  EXPECT_FALSE(v.pass);
  ASSERT_EQ(v.checks.size(), 3u);
  EXPECT_TRUE(v.checks[0].pass);
  EXPECT_FALSE(v.checks[1].pass);
  t.kind = "approximate";
  t.max_pixels_over_hard_limit = 1;
  t.max_mean_abs_diff = 0.01;
  m.mean_abs_diff = 0.02;
  EXPECT_FALSE(pov::judge(m, t, 3).pass);
  m.mean_abs_diff = 0.005;
  EXPECT_TRUE(pov::judge(m, t, 3).pass);
}

TEST(Report, EscapesHtml) {
  EXPECT_EQ(pov::html_escape("<b>\"a\" & 'b'</b>"), "&lt;b&gt;&quot;a&quot; &amp; &#39;b&#39;&lt;/b&gt;");
}

// `illum pov`'s path: a reference scene exported and rendered by POV-Ray at
// the scene's resolution.
TEST(ExportSceneFile, ReferenceSceneRendersInPovRay) {
  const fs::path dir = fresh_dir("export");
  pov::ExportOptions options;
  options.sdl_file = "glass.pov";
  options.image_file = "glass.png";
  RenderOverrides overrides;
  overrides.width = 80;
  overrides.height = 60;
  const pov::SdlExport e =
      pov::export_scene_file(fs::path(ILLUM_SOURCE_DIR) / "tests/scenes/raytrace_glass.json", overrides, options);
  EXPECT_TRUE(e.approximations.empty());
  write_file(dir / "glass.pov", e.sdl);
  write_file(dir / "glass.ini", e.ini);
  pov::RunOptions run;
  run.working_dir = dir;
  run.ini_file = "glass.ini";
  const pov::RunResult r = pov::run_povray(run);
  EXPECT_GE(r.trace_seconds, 0.0);
  EXPECT_GE(r.parse_seconds, 0.0);
  const Image image = pov::read_povray_png(dir / "glass.png");
  EXPECT_EQ(image.width, 80);
  EXPECT_EQ(image.height, 60);
}

// The overrides go through the session's one validating edit (issue 16):
// a bad one is refused naming it, one that makes the scene invalid with the
// scene file's own JSON path, and the export is of the overridden scene.
TEST(ExportSceneFile, OverridesAreCheckedByTheSessionNamingTheOverride) {
  const fs::path scene = fs::path(ILLUM_SOURCE_DIR) / "tests/scenes/raytrace_glass.json";
  const auto message = [&](const RenderOverrides& overrides) -> std::string {
    try {
      pov::export_scene_file(scene, overrides, {});
    } catch (const Error& e) {
      EXPECT_EQ(e.status(), Status::invalid_argument) << e.what();
      return e.what();
    }
    return "";
  };
  RenderOverrides narrow;
  narrow.width = 0;
  EXPECT_THAT(message(narrow), ::testing::StartsWith("width: must be at least 1"));
  RenderOverrides outside;
  outside.width = 80;
  outside.region = PixelRegion{70, 0, 20, 10};  // columns 70 to 89 of an 80-wide image
  EXPECT_THAT(message(outside), ::testing::StartsWith("render.region"));
  RenderOverrides passes;
  passes.passes = PassSet{Pass::diffuse};
  EXPECT_THAT(message(passes), ::testing::StartsWith("passes:"));
  RenderOverrides small;
  small.width = 40;
  small.height = 30;
  EXPECT_EQ(message(small), "");
  const pov::SdlExport e = pov::export_scene_file(scene, small, {});
  EXPECT_EQ(e.width, 40 * e.samples_x);  // POV-Ray renders the sample grid, box-filtered after
  EXPECT_EQ(e.height, 30 * e.samples_y);
}

TEST(ExportSceneFile, UnsafeIniFileNamesAreRefused) {
  pov::ExportOptions options;
  options.sdl_file = "a\"\nInput_File_Name=/etc/passwd";
  EXPECT_THROW(pov::make_ini(options, 8, 8), Error);
  options.sdl_file = "+Ibad.pov";
  EXPECT_THROW(pov::make_ini(options, 8, 8), Error);
}

// The reference suite covers what issue 6 asks for: at least 12 scenes, each
// method, model and raster shading, every light kind with attenuation, a
// mirror and glass, each scene with its thresholds entry or the default.
TEST(ReferenceScenes, CoverEveryMethodModelShadingLightKindMirrorAndGlass) {
  std::set<std::string> methods, models, shadings, attenuated_kinds;
  bool mirror = false, glass = false;
  int scenes = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(ILLUM_SOURCE_DIR) / "tests/scenes")) {
    if (entry.path().extension() != ".json" || entry.path().filename() == "thresholds.json") continue;
    const Scene scene = read_scene_file(entry.path());
    ++scenes;
    methods.insert(method_name(scene.render.method));
    models.insert(model_name(scene.render.model));
    if (scene.render.method == Method::raster) shadings.insert(shading_name(scene.render.shading));
    for (const Light& l : scene.lights) {
      const bool directional = std::holds_alternative<DirectionalLight>(l.kind);
      const bool attenuated = scene.render.model == Model::opengl && l.attenuation != glm::vec3(1, 0, 0);
      if (directional) attenuated_kinds.insert("directional");  // never attenuated (OpenGL 2.1 eq. 2.4)
      if (attenuated && std::holds_alternative<PointLight>(l.kind)) attenuated_kinds.insert("point");
      if (attenuated && std::holds_alternative<SpotLight>(l.kind)) attenuated_kinds.insert("spot");
    }
    if (scene.render.method == Method::raytrace)
      for (const Material& m : scene.materials) {
        mirror = mirror || m.reflect.r >= 0.5f;
        glass = glass || (m.transmit >= 0.5f && m.ior > 1.0f);
      }
  }
  EXPECT_GE(scenes, 12);
  EXPECT_EQ(methods, (std::set<std::string>{"raster", "raytrace", "radiosity"}));
  EXPECT_EQ(models, (std::set<std::string>{"phong", "opengl"}));
  EXPECT_EQ(shadings, (std::set<std::string>{"flat", "gouraud", "phong"}));
  EXPECT_EQ(attenuated_kinds, (std::set<std::string>{"point", "spot", "directional"}));
  EXPECT_TRUE(mirror);
  EXPECT_TRUE(glass);
}

}  // namespace
}  // namespace illum
