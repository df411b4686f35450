// The OpenGL model against OpenGL 2.1 section 2.14.1 equation 2.4, each term
// computed here from the specification's formula.
#include <cmath>

#include <gtest/gtest.h>

#include "core/shading/illumination.h"

namespace illum {
namespace {

// The camera sits at the origin of world space looking down -Z, so eye and
// world coordinates coincide and the infinite viewer's direction is (0,0,1).
Scene gl_scene(std::vector<Light> lights, Rgb global_ambient = Rgb(0.0f), bool local_viewer = false) {
  Scene s;
  s.render.model = Model::opengl;
  s.render.local_viewer = local_viewer;
  s.ambient = global_ambient;
  s.lights = std::move(lights);
  return s;
}

Material gl_material() {
  Material m;
  m.kd = {0.6f, 0.5f, 0.4f};
  m.ka = Rgb(0.2f, 0.3f, 0.1f);
  m.ks = {0.7f, 0.8f, 0.9f};
  m.n = 16.0f;
  m.emission = {0.01f, 0.02f, 0.03f};
  return m;
}

Light gl_light(LightKind kind) {
  Light l;
  l.kind = kind;
  l.ambient = {0.1f, 0.2f, 0.3f};
  l.diffuse = Rgb(0.9f, 0.8f, 0.7f);
  l.specular = Rgb(0.5f, 0.6f, 0.7f);
  return l;
}

// Equation 2.4 for one light, written out independently of the model code,
// as the render passes' terms: e; the ambient terms; the diffuse; the
// specular.
LocalTerms spec_terms(const Material& m, const Light& l, const glm::vec3& p, const glm::vec3& n,
                      const glm::vec3& vp_eye, Rgb global_ambient) {
  glm::vec3 vp;
  float att = 1.0f, spot = 1.0f;
  if (const auto* pl = std::get_if<PointLight>(&l.kind)) {
    vp = pl->position - p;
  } else if (const auto* sl = std::get_if<SpotLight>(&l.kind)) {
    vp = sl->position - p;
    const float c = glm::dot(-glm::normalize(vp), glm::normalize(sl->direction));
    spot = c >= std::cos(glm::radians(sl->cutoff)) ? std::pow(std::max(c, 0.0f), sl->exponent) : 0.0f;
  } else {
    vp = -std::get<DirectionalLight>(l.kind).direction;
  }
  if (!std::holds_alternative<DirectionalLight>(l.kind)) {
    const float d = glm::length(vp);
    att = 1.0f / (l.attenuation.x + l.attenuation.y * d + l.attenuation.z * d * d);
  }
  const glm::vec3 L = glm::normalize(vp);
  const float ndl = std::max(glm::dot(n, L), 0.0f);
  const glm::vec3 h = glm::normalize(L + vp_eye);
  const float f = glm::dot(n, L) > 0.0f ? 1.0f : 0.0f;
  const Rgb ka = *m.ka;
  return {m.emission, ka * global_ambient + att * spot * (ka * l.ambient), att * spot * (ndl * m.kd * *l.diffuse),
          att * spot * (f * std::pow(std::max(glm::dot(n, h), 0.0f), m.n) * m.ks * *l.specular)};
}

Rgb spec_formula(const Material& m, const Light& l, const glm::vec3& p, const glm::vec3& n,
                 const glm::vec3& vp_eye, Rgb global_ambient) {
  const LocalTerms t = spec_terms(m, l, p, n, vp_eye, global_ambient);
  return t.emission + t.ambient + t.diffuse + t.specular;
}

void expect_rgb_near(Rgb a, Rgb b, float tol = 2e-6f) {
  EXPECT_NEAR(a.r, b.r, tol);
  EXPECT_NEAR(a.g, b.g, tol);
  EXPECT_NEAR(a.b, b.b, tol);
}

TEST(OpenGLModel, PositionalLightWithAttenuationMatchesEquation2_4) {
  Light l = gl_light(PointLight{{1.0f, 2.0f, 3.0f}});
  l.attenuation = {0.5f, 0.1f, 0.02f};
  const Rgb ga(0.05f, 0.1f, 0.15f);
  const Illumination illum(gl_scene({l}, ga));
  const glm::vec3 p(0.2f, -0.1f, -4.0f), n = glm::normalize(glm::vec3(0.1f, 0.3f, 1.0f));
  const SurfacePoint sp{p, n, glm::normalize(-p)};
  expect_rgb_near(illum.shade(sp, gl_material()), spec_formula(gl_material(), l, p, n, {0, 0, 1}, ga));
}

TEST(OpenGLModel, PassTermsAreEquation2_4sTermsEachFromItsOwnPart) {
  // The render passes' split (local_terms, which the rasterizer and the
  // ray tracer both use) against the specification's terms computed here,
  // a spotlight with attenuation, per-light ambient and a local viewer.
  Light l = gl_light(SpotLight{{0.5f, 1.0f, 1.0f}, glm::normalize(glm::vec3(-0.1f, -0.3f, -1.0f)), 40.0f, 3.0f});
  l.attenuation = {0.5f, 0.1f, 0.02f};
  const Rgb ga(0.05f, 0.1f, 0.15f);
  const Illumination illum(gl_scene({l}, ga, true));
  const glm::vec3 p(0.2f, -0.1f, -4.0f), n = glm::normalize(glm::vec3(0.1f, 0.3f, 1.0f));
  const SurfacePoint sp{p, n, glm::normalize(-p)};
  const Material m = gl_material();
  const LocalTerms expected = spec_terms(m, l, p, n, glm::normalize(-p), ga);
  const auto& model = std::get<OpenGLModel>(illum.model());
  const LocalTerms t = local_terms(model, illum.lights(), sp, m);
  ASSERT_GT(expected.specular.r, 0.01f);  // inside the cone, a highlight
  EXPECT_EQ(t.emission, m.emission);
  expect_rgb_near(t.ambient, expected.ambient);
  expect_rgb_near(t.diffuse, expected.diffuse);
  expect_rgb_near(t.specular, expected.specular);
  // Regression net: the image's direct term is the two passes' sum, bit for
  // bit (direct_with adds them), and the unshadowed part to float rounding.
  EXPECT_EQ(illum.direct(0, sp, m), t.diffuse + t.specular);
  expect_rgb_near(illum.unshadowed(sp, m), t.emission + t.ambient, 1e-7f);
  const Illumination::LightTerms both = illum.light_terms(0, sp, m);
  EXPECT_EQ(both.direct, illum.direct(0, sp, m));
  EXPECT_EQ(both.terms.diffuse, t.diffuse);
  EXPECT_EQ(both.terms.specular, t.specular);
}

TEST(OpenGLModel, DirectionalLightIsNotAttenuated) {
  Light l = gl_light(DirectionalLight{glm::normalize(glm::vec3(-0.3f, -0.2f, -1.0f))});
  l.attenuation = {0.5f, 3.0f, 7.0f};  // must be ignored for w = 0
  const Illumination illum(gl_scene({l}));
  const glm::vec3 p(0.5f, 0.5f, -2.0f), n(0, 0, 1);
  const SurfacePoint sp{p, n, glm::normalize(-p)};
  expect_rgb_near(illum.shade(sp, gl_material()), spec_formula(gl_material(), l, p, n, {0, 0, 1}, Rgb(0.0f)));
}

TEST(OpenGLModel, LocalViewerUsesTheDirectionToTheEye) {
  Light l = gl_light(PointLight{{-1.0f, 1.0f, 0.0f}});
  const glm::vec3 p(1.5f, -0.5f, -3.0f), n = glm::normalize(glm::vec3(-0.2f, 0.1f, 1.0f));
  const SurfacePoint sp{p, n, glm::normalize(-p)};
  const Illumination local(gl_scene({l}, Rgb(0.0f), true));
  const Illumination infinite(gl_scene({l}, Rgb(0.0f), false));
  expect_rgb_near(local.shade(sp, gl_material()), spec_formula(gl_material(), l, p, n, glm::normalize(-p), Rgb(0.0f)));
  expect_rgb_near(infinite.shade(sp, gl_material()), spec_formula(gl_material(), l, p, n, {0, 0, 1}, Rgb(0.0f)));
  EXPECT_NE(local.shade(sp, gl_material()), infinite.shade(sp, gl_material()));
}

TEST(OpenGLModel, SpotlightEdgeCutsOffExactlyAtTheCutoffAngle) {
  Light l = gl_light(SpotLight{{0, 0, 0}, {0, 0, -1}, 30.0f, 4.0f});
  const Illumination illum(gl_scene({l}));
  const Material m = gl_material();
  // Points on the plane z = -2 at angles just inside and outside 30 degrees.
  for (float deg : {29.9f, 30.1f, 10.0f}) {
    const glm::vec3 p(2.0f * std::tan(glm::radians(deg)), 0.0f, -2.0f), n(0, 0, 1);
    const SurfacePoint sp{p, n, glm::normalize(-p)};
    expect_rgb_near(illum.shade(sp, m), spec_formula(m, l, p, n, {0, 0, 1}, Rgb(0.0f)));
  }
  const glm::vec3 outside(2.0f * std::tan(glm::radians(30.1f)), 0.0f, -2.0f);
  expect_rgb_near(illum.shade({outside, {0, 0, 1}, {0, 0, 1}}, m), m.emission);
}

TEST(OpenGLModel, BackFacingLightGivesOnlyAmbientAndEmission) {
  Light l = gl_light(PointLight{{0, 0, -10}});
  const Illumination illum(gl_scene({l}, Rgb(0.1f)));
  const glm::vec3 p(0, 0, -2), n(0, 0, 1);
  const Rgb c = illum.shade({p, n, {0, 0, 1}}, gl_material());
  const Material m = gl_material();
  const float d = 8.0f;
  (void)d;  // attenuation is (1,0,0): the light ambient term is unattenuated
  expect_rgb_near(c, m.emission + *m.ka * Rgb(0.1f) + *m.ka * l.ambient);
}

TEST(OpenGLModel, KaDefaultsToKd) {
  Material m;
  m.kd = {0.3f, 0.4f, 0.5f};
  const Illumination illum(gl_scene({}, Rgb(1.0f)));
  expect_rgb_near(illum.shade({{0, 0, -1}, {0, 0, 1}, {0, 0, 1}}, m), m.kd);
}

TEST(OpenGLModel, TwoSidedLightingDecidesWhetherBackFacesAreReversed) {
  Scene one = gl_scene({});
  EXPECT_FALSE(Illumination(one).reverses_back_faces());
  one.render.two_sided = true;
  EXPECT_TRUE(Illumination(one).reverses_back_faces());
}

TEST(OpenGLModel, EyeSpaceLightFollowsTheCamera) {
  // A miner's-helmet light at the eye: moving the camera moves the light.
  Light l = gl_light(PointLight{{0, 0, 0}});
  l.eye_space = true;
  Scene s = gl_scene({l});
  s.camera.world_from_camera[3] = glm::vec4(5.0f, 0.0f, 0.0f, 1.0f);
  const Illumination illum(s);
  EXPECT_EQ(illum.lights()[0].position, glm::vec3(5.0f, 0.0f, 0.0f));
}

}  // namespace
}  // namespace illum
