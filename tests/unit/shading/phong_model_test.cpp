// Phong's illumination model, term by term, against hand computation from the
// seed's formula: Ij = Iaj kdj + sum Ipj (kdj cos(phi)/d + ksj cos^n(theta)).
#include <cmath>

#include <gtest/gtest.h>

#include "core/shading/illumination.h"

namespace illum {
namespace {

Scene one_light_scene(Light light, Rgb ambient = Rgb(0.0f)) {
  Scene s;
  s.ambient = ambient;
  s.lights = {light};
  s.render.model = Model::phong;
  return s;
}

Material material(Rgb kd, Rgb ks, float n) {
  Material m;
  m.kd = kd;
  m.ks = ks;
  m.n = n;
  return m;
}

Light point_light(glm::vec3 p, Rgb color) {
  Light l;
  l.kind = PointLight{p};
  l.color = color;
  return l;
}

TEST(PhongModel, AmbientTermIsIaTimesKdPerChannel) {
  const Illumination illum(one_light_scene(point_light({0, 0, -10}, Rgb(1.0f)), Rgb(0.2f, 0.4f, 0.6f)));
  const SurfacePoint p{{0, 0, 0}, {0, 0, 1}, {0, 0, 1}};
  // The light is behind the surface: only the ambient term remains.
  const Rgb c = illum.shade(p, material({0.5f, 0.25f, 1.0f}, Rgb(1.0f), 10.0f));
  EXPECT_FLOAT_EQ(c.r, 0.2f * 0.5f);
  EXPECT_FLOAT_EQ(c.g, 0.4f * 0.25f);
  EXPECT_FLOAT_EQ(c.b, 0.6f * 1.0f);
}

TEST(PhongModel, DiffuseTermFollowsLambertsCosineLaw) {
  // Light at 60 degrees from the normal: cos(phi) = 0.5.
  const float a = glm::radians(60.0f);
  const glm::vec3 light_pos(std::sin(a) * 5.0f, 0.0f, std::cos(a) * 5.0f);
  const Illumination illum(one_light_scene(point_light(light_pos, {1.0f, 0.5f, 0.25f})));
  const SurfacePoint p{{0, 0, 0}, {0, 0, 1}, {0, 0, 1}};
  const Rgb c = illum.shade(p, material({0.8f, 0.8f, 0.4f}, Rgb(0.0f), 1.0f));
  EXPECT_NEAR(c.r, 1.0f * 0.8f * 0.5f, 1e-6f);
  EXPECT_NEAR(c.g, 0.5f * 0.8f * 0.5f, 1e-6f);
  EXPECT_NEAR(c.b, 0.25f * 0.4f * 0.5f, 1e-6f);
}

TEST(PhongModel, LinearFalloffDividesOnlyTheDiffuseTermByDistance) {
  Light l = point_light({0, 0, 4}, Rgb(1.0f));
  l.falloff = Falloff::linear;
  const Illumination illum(one_light_scene(l));
  // Viewer on the reflection direction: cos(theta) = 1, so specular = ks.
  const SurfacePoint p{{0, 0, 0}, {0, 0, 1}, {0, 0, 1}};
  const Rgb c = illum.shade(p, material(Rgb(0.8f), Rgb(0.3f), 20.0f));
  EXPECT_NEAR(c.r, 0.8f * 1.0f / 4.0f + 0.3f, 1e-6f);
}

TEST(PhongModel, SpecularTermIsKsTimesCosThetaToTheN) {
  // L at 45 degrees in the xz plane; R is its mirror image; the viewer is
  // 20 degrees off R, so cos(theta) = cos(20 deg).
  const float a = glm::radians(45.0f);
  const glm::vec3 to_light(-std::sin(a), 0.0f, std::cos(a));
  const glm::vec3 r(std::sin(a), 0.0f, std::cos(a));
  const float off = glm::radians(20.0f);
  const glm::vec3 v(std::sin(a + off), 0.0f, std::cos(a + off));
  ASSERT_NEAR(glm::dot(r, v), std::cos(off), 1e-6f);
  const Illumination illum(one_light_scene(point_light(to_light * 3.0f, Rgb(0.9f))));
  const SurfacePoint p{{0, 0, 0}, {0, 0, 1}, v};
  const Rgb c = illum.shade(p, material(Rgb(0.0f), {0.5f, 0.4f, 0.3f}, 7.0f));
  const float spec = std::pow(std::cos(off), 7.0f);
  EXPECT_NEAR(c.r, 0.9f * 0.5f * spec, 1e-6f);
  EXPECT_NEAR(c.g, 0.9f * 0.4f * spec, 1e-6f);
  EXPECT_NEAR(c.b, 0.9f * 0.3f * spec, 1e-6f);
}

TEST(PhongModel, PassTermsAreTheSeedsTermsEachFromItsOwnPart) {
  // The render passes' split (local_terms, which the rasterizer and the
  // ray tracer both use) against the seed's terms by hand: L at 45 degrees
  // at distance 4 with the 1/d falloff, the viewer 20 degrees off R.
  const float a = glm::radians(45.0f), off = glm::radians(20.0f);
  const glm::vec3 to_light(-std::sin(a), 0.0f, std::cos(a));
  const glm::vec3 v(std::sin(a + off), 0.0f, std::cos(a + off));
  Light l = point_light(to_light * 4.0f, {0.9f, 0.8f, 0.7f});
  l.falloff = Falloff::linear;
  const Rgb ia(0.1f, 0.2f, 0.3f);
  const Illumination illum(one_light_scene(l, ia));
  const SurfacePoint p{{0, 0, 0}, {0, 0, 1}, v};
  const Material m = material({0.6f, 0.5f, 0.4f}, {0.5f, 0.4f, 0.3f}, 7.0f);
  const LocalTerms t = local_terms(std::get<PhongModel>(illum.model()), illum.lights(), p, m);
  const float cos_phi = std::cos(a), spec = std::pow(std::cos(off), 7.0f);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(t.emission[c], 0.0f);
    EXPECT_FLOAT_EQ(t.ambient[c], ia[c] * m.kd[c]);
    EXPECT_NEAR(t.diffuse[c], l.color[c] * m.kd[c] * cos_phi / 4.0f, 1e-6f);
    EXPECT_NEAR(t.specular[c], l.color[c] * m.ks[c] * spec, 1e-6f);
  }
  // Regression net: they sum to the image's colour to float rounding (its
  // Ip (kd cos/d + ks cos^n) is one product where the passes take two).
  const Rgb sum = t.emission + t.ambient + t.diffuse + t.specular, shade = illum.shade(p, m);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c], shade[c], 2e-7f);
}

TEST(PhongModel, CosThetaIsClampedAtZeroWhenViewerIsFarFromR) {
  const Illumination illum(one_light_scene(point_light({-1, 0, 1}, Rgb(1.0f))));
  // Viewer opposite R (R = (1,0,1)/sqrt2): R.V < 0, so no highlight.
  const SurfacePoint p{{0, 0, 0}, {0, 0, 1}, glm::normalize(glm::vec3(-1, 0, 0.01f))};
  const Rgb c = illum.shade(p, material(Rgb(0.0f), Rgb(1.0f), 1.0f));
  EXPECT_EQ(c, Rgb(0.0f));
}

TEST(PhongModel, NoLightContributionWhereNDotLIsNotPositive) {
  // Grazing light (N.L = 0): neither diffuse nor specular, even with n = 0.
  const Illumination illum(one_light_scene(point_light({5, 0, 0}, Rgb(1.0f)), Rgb(0.1f)));
  const SurfacePoint p{{0, 0, 0}, {0, 0, 1}, {1, 0, 0}};
  const Rgb c = illum.shade(p, material(Rgb(0.5f), Rgb(1.0f), 0.0f));
  EXPECT_FLOAT_EQ(c.r, 0.1f * 0.5f);
}

TEST(PhongModel, DirectionalLightUsesDistanceOne) {
  Light l;
  l.kind = DirectionalLight{glm::vec3(0, 0, -1)};
  l.falloff = Falloff::linear;  // ignored: directional lights are at d = 1
  const Illumination illum(one_light_scene(l));
  const SurfacePoint p{{3, 4, 5}, {0, 0, 1}, {1, 0, 0}};
  const Rgb c = illum.shade(p, material(Rgb(0.6f), Rgb(0.0f), 1.0f));
  EXPECT_NEAR(c.r, 0.6f, 1e-6f);
}

TEST(PhongModel, LightsAddUp) {
  Scene s = one_light_scene(point_light({0, 0, 2}, Rgb(0.3f)), Rgb(0.1f));
  s.lights.push_back(point_light({0, 0, 9}, Rgb(0.2f)));
  const Illumination illum(s);
  const SurfacePoint p{{0, 0, 0}, {0, 0, 1}, {0, 0, 1}};
  const Rgb c = illum.shade(p, material(Rgb(0.5f), Rgb(0.25f), 3.0f));
  EXPECT_NEAR(c.r, 0.1f * 0.5f + 0.3f * (0.5f + 0.25f) + 0.2f * (0.5f + 0.25f), 1e-6f);
}

TEST(PhongModel, SpotlightIsZeroOutsideItsCone) {
  Light l;
  l.kind = SpotLight{{0, 0, 5}, {0, 0, -1}, 10.0f, 0.0f};
  const Illumination illum(one_light_scene(l));
  const Material m = material(Rgb(1.0f), Rgb(0.0f), 1.0f);
  // On the axis: lit. 2 units off at distance 5: atan(2/5) = 21.8 deg > 10 deg.
  EXPECT_GT(illum.shade({{0, 0, 0}, {0, 0, 1}, {0, 0, 1}}, m).r, 0.99f);
  EXPECT_EQ(illum.shade({{2, 0, 0}, {0, 0, 1}, {0, 0, 1}}, m), Rgb(0.0f));
}

TEST(PhongModel, BackFacesAreLitWithTheNormalReversed) {
  const Illumination illum(one_light_scene(point_light({0, 0, 1}, Rgb(1.0f))));
  EXPECT_TRUE(illum.reverses_back_faces());
}

}  // namespace
}  // namespace illum
