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
#include <array>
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

// The raster methods: every shading method under both models, untextured
// and textured (GL_MODULATE with the separate specular colour under flat and
// Gouraud shading), the OpenGL scene with emission and per-light ambient.
INSTANTIATE_TEST_SUITE_P(
    Raster, PassesSum,
    testing::Values(SumCase{"raster_phong_flat", Method::raster, Model::phong, Shading::flat, Pass::diffuse},
                    SumCase{"raster_phong_gouraud", Method::raster, Model::phong, Shading::gouraud, Pass::specular},
                    SumCase{"raster_phong_phong", Method::raster, Model::phong, Shading::phong, Pass::specular},
                    SumCase{"raster_opengl_flat", Method::raster, Model::opengl, Shading::flat, Pass::emission},
                    SumCase{"raster_opengl_flat", Method::raster, Model::opengl, Shading::gouraud, Pass::emission},
                    SumCase{"raster_opengl_flat", Method::raster, Model::opengl, Shading::phong, Pass::emission},
                    SumCase{"raster_opengl_gouraud", Method::raster, Model::opengl, Shading::flat, Pass::ambient},
                    SumCase{"raster_opengl_gouraud", Method::raster, Model::opengl, Shading::gouraud, Pass::specular},
                    SumCase{"raster_opengl_phong", Method::raster, Model::opengl, Shading::phong, Pass::specular},
                    SumCase{"raster_phong_texture", Method::raster, Model::phong, Shading::flat, Pass::diffuse},
                    SumCase{"raster_phong_texture", Method::raster, Model::phong, Shading::gouraud, Pass::diffuse},
                    SumCase{"raster_phong_texture", Method::raster, Model::phong, Shading::phong, Pass::diffuse},
                    SumCase{"raster_phong_texture", Method::raster, Model::opengl, Shading::gouraud, Pass::ambient}));

// Radiosity (one model: it lights with its solution and the lamps' diffuse
// term): the Cornell box and the raster scene solved.
INSTANTIATE_TEST_SUITE_P(
    Radiosity, PassesSum,
    testing::Values(SumCase{"cornell_box", Method::radiosity, Model::phong, Shading::phong, Pass::direct},
                    SumCase{"raster_phong_gouraud", Method::radiosity, Model::phong, Shading::phong, Pass::indirect}));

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
  EXPECT_EQ(parse_pass_list("all", Method::raster, "--passes"), method_passes(Method::raster));
  EXPECT_EQ(parse_pass_list("all", Method::raster, "--passes").list().size(), 9u);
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


// ---- raster (core/raster/raster_passes.h) ----

Passes render_raster(const Scene& scene, int samples = 1) {
  RenderOverrides o;
  o.method = Method::raster;
  o.samples = samples;
  o.passes = method_passes(Method::raster);
  Progress progress;
  RenderResult r = Session(scene).render_with_passes(o, progress);
  return {std::move(r.image), std::move(r.passes)};
}

Image render_raster_image(const Scene& scene, int samples = 1) {
  RenderOverrides o;
  o.method = Method::raster;
  o.samples = samples;
  Progress progress;
  return Session(scene).render(o, progress);
}

// The scene with only one term left: `keep` is the pass whose term stays
// (emission, ambient, diffuse or specular), every other source of light off.
Scene only_term(Scene s, Pass keep) {
  if (keep != Pass::ambient) s.ambient = Rgb(0.0f);
  s.background = Rgb(0.0f);
  for (Material& m : s.materials) {
    if (keep != Pass::diffuse && keep != Pass::ambient) m.kd = Rgb(0.0f);  // Phong's ambient is Ia kd
    if (keep != Pass::ambient) m.ka = Rgb(0.0f);
    if (keep != Pass::specular) m.ks = Rgb(0.0f);
    if (keep != Pass::emission) m.emission = Rgb(0.0f);
  }
  for (Light& light : s.lights) {
    if (keep != Pass::ambient) light.ambient = Rgb(0.0f);
    if (keep == Pass::ambient || keep == Pass::emission) light.color = Rgb(0.0f), light.diffuse = light.specular = Rgb(0.0f);
  }
  return s;
}

// The raster scene with its lights and ambient dimmed so that nothing, no
// vertex colour nor sample, reaches the clamp.
Scene dimmed(Scene s, float by) {
  s.ambient *= by;
  for (Light& light : s.lights) {
    light.color *= by;
    light.ambient *= by;
    if (light.diffuse) *light.diffuse *= by;
    if (light.specular) *light.specular *= by;
  }
  for (Material& m : s.materials) m.emission *= by;
  return s;
}

float image_max(const Image& image) {
  float m = 0.0f;
  for (const glm::vec4& p : image.pixels) m = std::max({m, p.r, p.g, p.b});
  return m;
}

TEST(RasterPasses, EachPassIsItsTermRenderedAlone) {
  // A closed-form decomposition the passes' code does not use: with every
  // other term switched off, the image is that term alone. Dimmed, so that
  // no vertex colour is clamped (where one is, the passes hold its share of
  // the clamped colour instead: GouraudPassesOfAClampedVertexSumToItsClampedColour).
  // Two scenes: emission and per-light ambient in one, specular in the other.
  for (Shading shading : {Shading::flat, Shading::gouraud, Shading::phong})
    for (Model model : {Model::phong, Model::opengl}) {
      std::array<float, 4> largest{};  // each term's largest value over both scenes
      const std::string what = std::string(model_name(model)) + " model, shading " + std::to_string(int(shading));
      for (const char* file : {"raster_opengl_flat", "raster_opengl_gouraud"}) {
        Scene scene = dimmed(scene_file(file), 0.5f);
        scene.render.model = model;
        scene.render.shading = shading;
        const Passes all = render_raster(scene);
        ASSERT_LT(image_max(all.image), 0.99f) << file << ": not dim enough for this test";
        for (Pass term : {Pass::emission, Pass::ambient, Pass::diffuse, Pass::specular}) {
          const Image alone = render_raster_image(only_term(scene, term));
          EXPECT_LE(largest_difference(all.passes, term, alone), 1e-6f) << pass_name(term) << ", " << file << ", " << what;
          float& m = largest[static_cast<std::size_t>(term)];
          m = std::max(m, pass_max(all.passes, term));
        }
        EXPECT_EQ(all.passes.find(Pass::reflection), nullptr);  // the z-buffer has no such term
        for (std::size_t i = 0; i < all.image.pixels.size(); ++i) {
          const Rgb background = pass_at(all.passes, Pass::background, i);
          EXPECT_EQ(background, all.image.pixels[i].a == 0.0f ? scene.background : Rgb(0.0f)) << i;
        }
      }
      for (Pass term : {Pass::emission, Pass::ambient, Pass::diffuse, Pass::specular}) {
        if (model == Model::opengl || term != Pass::emission) {
          EXPECT_GT(largest[static_cast<std::size_t>(term)], 0.01f) << pass_name(term) << " is empty, " << what;
        }
      }
    }
}

TEST(RasterPasses, GouraudPassesOfAClampedVertexSumToItsClampedColour) {
  // The fixed pipeline clamps each vertex colour before interpolating it
  // (OpenGL 2.1 section 2.14.8). Made bright, many vertices clamp: the
  // passes then split the clamped colour (so they sum to the image itself,
  // not to a brighter unclamped sum), each term keeping its share.
  for (Model model : {Model::phong, Model::opengl}) {
    Scene scene = scene_file("raster_opengl_gouraud");
    const std::vector<Light> lights = scene.lights;
    for (int copy = 0; copy < 3; ++copy) scene.lights.insert(scene.lights.end(), lights.begin(), lights.end());
    scene.render.model = model;
    scene.render.shading = Shading::gouraud;
    const Passes r = render_raster(scene);
    std::size_t saturated = 0;
    float worst = 0.0f;
    for (std::size_t i = 0; i < r.image.pixels.size(); ++i) {
      const Rgb sum = summed(r.passes, i);
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(sum[c] - r.image.pixels[i][c]));
      saturated += r.image.pixels[i].r == 1.0f;
      for (Pass term : {Pass::emission, Pass::ambient, Pass::diffuse, Pass::specular})
        EXPECT_TRUE(glm::all(glm::greaterThanEqual(pass_at(r.passes, term, i), Rgb(0.0f)))) << i;
    }
    EXPECT_LE(worst, 1e-6f) << model_name(model);
    EXPECT_GT(saturated, r.image.pixels.size() / 20) << "too few clamped pixels for the test to mean anything";
  }
}

TEST(RasterPasses, MultisampledPassesAreBoxFilteredAsTheImage) {
  // 4 samples a pixel, nothing clamped: the image's box filter of the
  // samples' colours is the passes' filter of their terms, summed.
  for (Shading shading : {Shading::flat, Shading::gouraud, Shading::phong}) {
    Scene scene = dimmed(scene_file("raster_phong_gouraud"), 0.5f);
    scene.render.shading = shading;
    const Passes r = render_raster(scene, 4);
    ASSERT_LT(image_max(r.image), 0.99f);
    std::size_t edge = 0;
    float worst = 0.0f;
    for (std::size_t i = 0; i < r.image.pixels.size(); ++i) {
      const Rgb sum = summed(r.passes, i);
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(sum[c] - r.image.pixels[i][c]));
      edge += r.image.pixels[i].a > 0.0f && r.image.pixels[i].a < 1.0f;
    }
    EXPECT_LE(worst, 1e-6f) << int(shading);
    EXPECT_GT(edge, 50u) << "no partly covered pixels: the filter is not exercised";
  }
}

TEST(RasterPasses, UtilityPassesAgreeWithTheRayTracersOnTheSameScene) {
  // An independent check: the ray tracer finds its hits with Embree, the
  // rasterizer by scan conversion and perspective-correct barycentrics. At
  // pixels whose 3 x 3 neighbourhood shows one object in both, depth,
  // normal and indices must agree.
  Scene scene = scene_file("raster_phong_phong");
  const Passes raster = render_raster(scene);
  const Passes traced = render_all(scene, Method::raytrace, method_passes(Method::raster));
  const int w = raster.image.width, h = raster.image.height;
  const auto object = [&](const Passes& p, int x, int y) {
    return p.passes.find(Pass::object_index)->values[static_cast<std::size_t>(y) * w + x];
  };
  std::size_t compared = 0, index_agree = 0, pixels = 0;
  float depth_error = 0.0f, normal_error = 0.0f;
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      ++pixels;
      index_agree += object(raster, x, y) == object(traced, x, y) &&
                     raster.passes.find(Pass::material_index)->values[i] == traced.passes.find(Pass::material_index)->values[i];
      bool interior = object(raster, x, y) > 0.0f;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          interior = interior && object(raster, x + dx, y + dy) == object(raster, x, y) &&
                     object(traced, x + dx, y + dy) == object(raster, x, y);
      if (!interior) continue;
      ++compared;
      const float dr = raster.passes.find(Pass::depth)->values[i], dt = traced.passes.find(Pass::depth)->values[i];
      depth_error = std::max(depth_error, std::fabs(dr - dt) / dt);
      normal_error = std::max(normal_error, glm::length(pass_at(raster.passes, Pass::normal, i) -
                                                        pass_at(traced.passes, Pass::normal, i)));
    }
  EXPECT_GT(compared, pixels / 3);
  EXPECT_GE(static_cast<double>(index_agree), 0.99 * static_cast<double>(pixels));
  EXPECT_LE(depth_error, 1e-4f);
  EXPECT_LE(normal_error, 1e-3f);
}

TEST(RasterPasses, PassesLeaveTheImageBitIdentical) {
  for (Shading shading : {Shading::flat, Shading::gouraud, Shading::phong}) {
    Scene scene = scene_file("raster_phong_texture");
    scene.render.shading = shading;
    const Passes r = render_raster(scene, 4);
    const Image plain = render_raster_image(scene, 4);
    ASSERT_EQ(plain.pixels.size(), r.image.pixels.size());
    EXPECT_TRUE(std::equal(plain.pixels.begin(), plain.pixels.end(), r.image.pixels.begin())) << int(shading);
  }
}

}  // namespace
}  // namespace illum
