// Render passes (issue 15, part 1): the seed's terms of I, one pass each.
// What must hold for every method and model where a term exists:
// - the summed passes partition the image: per pixel, with one sample, the
//   combined image is the display clamp of their sum (1e-6);
// - each term is the term, not just a share that happens to add up: the
//   diffuse pass equals the whole image of the same scene rendered with
//   every other term switched off (ks 0, no ambient, black background), and
//   likewise the specular and reflection passes, a closed-form decomposition
//   of the equation the render itself does not use;
// - utility passes say what was hit.
// The scenes are the suite's own scene files (tests/scenes), at their
// defaults apart from one sample per pixel.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "core/base/render_passes.h"
#include "core/render/session.h"
#include "core/scene/scene_io.h"
#include "core/util/error.h"

namespace illum {
namespace {

Scene scene_file(const std::string& name) {
  return read_scene_file(std::filesystem::path(ILLUM_SOURCE_DIR) / "tests" / "scenes" / (name + ".json"));
}

struct Passes {
  Image image;
  PassBuffers passes;
};

Passes render_all(const Scene& scene, Method method, PassSet passes = {}) {
  RenderOverrides o;
  o.method = method;
  o.samples = 1;
  o.passes = passes.empty() ? method_passes(method) : passes;
  Progress progress;
  RenderResult r = Session(scene).render_with_passes(o, progress);
  return {std::move(r.image), std::move(r.passes)};
}

Image render_image(const Scene& scene, Method method) {
  RenderOverrides o;
  o.method = method;
  o.samples = 1;
  Progress progress;
  return Session(scene).render(o, progress);
}

Rgb pass_at(const PassBuffers& b, Pass pass, std::size_t pixel) {
  const PassBuffer* buffer = b.find(pass);
  if (!buffer) return Rgb(0.0f);
  const float* v = &buffer->values[pixel * 3];
  return Rgb(v[0], v[1], v[2]);
}

Rgb summed(const PassBuffers& b, std::size_t pixel) {
  Rgb sum(0.0f);
  for (std::size_t k = 0; k < kSummedPassCount; ++k) sum += pass_at(b, static_cast<Pass>(k), pixel);
  return sum;
}

// Largest |clamp(sum of passes) - image| over the pixels' RGB.
float sum_error(const Passes& r) {
  float worst = 0.0f;
  for (std::size_t i = 0; i < r.image.pixels.size(); ++i) {
    const Rgb s = glm::clamp(summed(r.passes, i), Rgb(0.0f), Rgb(1.0f));
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(s[c] - r.image.pixels[i][c]));
  }
  return worst;
}

float pass_max(const PassBuffers& b, Pass pass) {
  const PassBuffer* buffer = b.find(pass);
  return buffer ? *std::max_element(buffer->values.begin(), buffer->values.end()) : 0.0f;
}

struct SumCase {
  const char* scene;
  Method method;
  Model model;
  Shading shading;
  Pass nonzero;  // a term the scene must show (so the test is not vacuous)
};

class PassesSum : public testing::TestWithParam<SumCase> {};

TEST_P(PassesSum, SummedPassesAreTheImageBeforeClamping) {
  const SumCase& c = GetParam();
  Scene scene = scene_file(c.scene);
  scene.render.model = c.model;
  scene.render.shading = c.shading;
  const Passes r = render_all(scene, c.method);
  ASSERT_EQ(r.passes.width, r.image.width);
  EXPECT_LE(sum_error(r), 1e-6f) << c.scene;
  EXPECT_GT(pass_max(r.passes, c.nonzero), 0.02f) << c.scene << ": " << pass_name(c.nonzero) << " pass is empty";
}

INSTANTIATE_TEST_SUITE_P(
    RayTrace, PassesSum,
    testing::Values(SumCase{"raytrace_phong_shadows", Method::raytrace, Model::phong, Shading::phong, Pass::specular},
                    SumCase{"raytrace_mirror", Method::raytrace, Model::phong, Shading::phong, Pass::reflection},
                    SumCase{"raytrace_glass", Method::raytrace, Model::phong, Shading::phong, Pass::transmission},
                    SumCase{"raytrace_fresnel", Method::raytrace, Model::phong, Shading::phong, Pass::transmission},
                    SumCase{"raytrace_area_light", Method::raytrace, Model::phong, Shading::phong, Pass::diffuse},
                    SumCase{"raytrace_texture", Method::raytrace, Model::phong, Shading::phong, Pass::reflection},
                    SumCase{"raytrace_opengl_spot", Method::raytrace, Model::opengl, Shading::phong, Pass::reflection},
                    SumCase{"raster_opengl_flat", Method::raytrace, Model::opengl, Shading::phong, Pass::emission},
                    SumCase{"raytrace_glass", Method::raytrace, Model::opengl, Shading::phong, Pass::ambient}));

// Every pixel's |a - b| over RGB, a clamped (the image it is held against is).
float largest_difference(const PassBuffers& passes, Pass pass, const Image& image) {
  float worst = 0.0f;
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const Rgb a = glm::clamp(pass_at(passes, pass, i), Rgb(0.0f), Rgb(1.0f));
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(a[c] - image.pixels[i][c]));
  }
  return worst;
}

// Which terms a scene keeps.
struct Terms {
  bool diffuse = false, specular = false, reflection = false;
};

// The scene with only the terms `keep` left on.
Scene only(Scene s, Terms keep) {
  const bool diffuse = keep.diffuse, specular = keep.specular, reflection = keep.reflection;
  s.ambient = Rgb(0.0f);
  s.background = Rgb(0.0f);
  for (Material& m : s.materials) {
    if (!diffuse) m.kd = Rgb(0.0f);
    if (!specular) m.ks = Rgb(0.0f);
    if (!reflection) m.reflect = Rgb(0.0f);
    m.emission = Rgb(0.0f);
  }
  return s;
}

TEST(RenderPasses, DiffuseSpecularAndReflectionPassesAreTheImagesOfThoseTermsAlone) {
  // The mirror scene: opaque surfaces only, so switching a term off
  // changes nothing but that term (shadows stay as they were).
  for (Model model : {Model::phong, Model::opengl}) {
    Scene scene = scene_file("raytrace_mirror");
    scene.render.model = model;
    const Passes all = render_all(scene, Method::raytrace);
    const Image diffuse = render_image(only(scene, {.diffuse = true}), Method::raytrace);
    const Image specular = render_image(only(scene, {.specular = true}), Method::raytrace);
    EXPECT_LE(largest_difference(all.passes, Pass::diffuse, diffuse), 1e-6f) << model_name(model);
    EXPECT_LE(largest_difference(all.passes, Pass::specular, specular), 1e-6f) << model_name(model);
    // The reflection pass: with reflection on, minus with it off, is what
    // arrives by the mirror rays; both images stay below 1 here.
    Scene no_mirror = scene;
    for (Material& m : no_mirror.materials) m.reflect = Rgb(0.0f);
    const Image without = render_image(no_mirror, Method::raytrace);
    float worst = 0.0f;
    for (std::size_t i = 0; i < without.pixels.size(); ++i) {
      const Rgb arrived = Rgb(all.image.pixels[i]) - Rgb(without.pixels[i]);
      if (glm::any(glm::greaterThanEqual(Rgb(all.image.pixels[i]), Rgb(1.0f)))) continue;  // clamped
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(arrived[c] - pass_at(all.passes, Pass::reflection, i)[c]));
    }
    EXPECT_LE(worst, 2e-6f) << model_name(model);
  }
}

TEST(RenderPasses, UtilityPassesNameWhatEachPixelSees) {
  const Scene scene = scene_file("raytrace_phong_shadows");
  const Passes r = render_all(scene, Method::raytrace);
  const PassBuffer* depth = r.passes.find(Pass::depth);
  const PassBuffer* object = r.passes.find(Pass::object_index);
  const PassBuffer* material = r.passes.find(Pass::material_index);
  ASSERT_TRUE(depth && object && material && r.passes.find(Pass::normal));
  std::size_t hits = 0;
  for (std::size_t i = 0; i < r.image.pixels.size(); ++i) {
    const bool hit = r.image.pixels[i].a > 0.5f;
    const Rgb n = pass_at(r.passes, Pass::normal, i);
    if (!hit) {
      EXPECT_EQ(depth->values[i], kBackgroundDepth);
      EXPECT_EQ(object->values[i], 0.0f);
      EXPECT_EQ(n, Rgb(0.0f));
      continue;
    }
    ++hits;
    EXPECT_GT(depth->values[i], 0.0f);
    EXPECT_LT(depth->values[i], 1e4f);
    EXPECT_GE(object->values[i], 1.0f);
    EXPECT_LE(object->values[i], static_cast<float>(scene.objects.size()));
    EXPECT_GE(material->values[i], 1.0f);
    EXPECT_LE(material->values[i], static_cast<float>(scene.materials.size()));
    EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f);
  }
  EXPECT_GT(hits, r.image.pixels.size() / 4);
}

TEST(RenderPasses, NoPassesLeavesTheImageBitIdentical) {
  const Scene scene = scene_file("raytrace_glass");
  const Passes r = render_all(scene, Method::raytrace);
  const Image plain = render_image(scene, Method::raytrace);
  ASSERT_EQ(plain.pixels.size(), r.image.pixels.size());
  EXPECT_TRUE(std::equal(plain.pixels.begin(), plain.pixels.end(), r.image.pixels.begin()));
}

TEST(RenderPasses, RegionCropsThePassesWithTheImage) {
  const Scene scene = scene_file("raytrace_mirror");
  const Passes full = render_all(scene, Method::raytrace);
  RenderOverrides o;
  o.method = Method::raytrace;
  o.samples = 1;
  o.passes = {Pass::diffuse, Pass::depth};
  o.region = PixelRegion{10, 20, 40, 30};
  Progress progress;
  const RenderResult r = Session(scene).render_with_passes(o, progress);
  ASSERT_EQ(r.passes.width, 40);
  ASSERT_EQ(r.passes.height, 30);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      const std::size_t in_full = static_cast<std::size_t>(y + 20) * full.image.width + (x + 10);
      EXPECT_EQ(pass_at(r.passes, Pass::diffuse, static_cast<std::size_t>(y) * 40 + x),
                pass_at(full.passes, Pass::diffuse, in_full));
    }
}

TEST(RenderPasses, PassListsAreParsedWithMessagesNamingTheBadName) {
  EXPECT_EQ(parse_pass_list("diffuse,specular", Method::raytrace, "--passes"),
            (PassSet{Pass::diffuse, Pass::specular}));
  EXPECT_EQ(parse_pass_list("all", Method::raytrace, "--passes"), method_passes(Method::raytrace));
  EXPECT_THROW(parse_pass_list("all", Method::raster, "--passes"), Error);  // none yet
  try {
    parse_pass_list("diffuse,glossy", Method::raytrace, "--passes");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'glossy' is not a pass"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--passes"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_pass_list("diffuse,diffuse", Method::raytrace, "--passes"), Error);
  EXPECT_THROW(parse_pass_list("", Method::raytrace, "--passes"), Error);
  try {
    parse_pass_list("reflection", Method::raster, "--passes");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'reflection' is not a pass of the raster method"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace illum
