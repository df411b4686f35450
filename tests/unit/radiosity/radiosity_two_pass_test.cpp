// The two-pass display (issue 13, "Images without blotches"): the lamps'
// direct light per pixel, exactly as the ray tracer shades its diffuse term,
// plus the radiosity solution's indirect light. Reference: the ray tracer's
// own image (core/raytrace, code apart from the radiosity solve), not a
// golden file.
#include <cstdio>
#include <cmath>

#include <gtest/gtest.h>

#include "core/geometry/scene_geometry.h"
#include "core/radiosity/radiosity_renderer.h"
#include "core/raytrace/ray_tracer.h"
#include "core/scene/look_at.h"
#include "core/scene/primitives.h"
#include "tests/unit/radiosity/radiosity_test_scenes.h"

namespace illum {
namespace {

// A floor (kd 0.7, the only non-black surface), a black box and a black
// back wall casting shadows on it, lit by a point lamp, a spotlight and a
// directional lamp; every ks 0 and no ambient, so that the ray tracer's
// image is its diffuse term alone.
Scene floor_only_scene() {
  Scene s;
  Material floor, black;
  floor.name = "floor";
  floor.kd = Rgb(0.7f, 0.6f, 0.5f);
  black.name = "black";
  black.kd = Rgb(0.0f);
  s.materials = {floor, black};
  s.objects.push_back(quad_object("floor", 0, {-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {2, 0, -2}));
  s.objects.push_back(quad_object("back", 1, {-2, 0, -2}, {2, 0, -2}, {2, 2, -2}, {-2, 2, -2}));
  Object box;
  box.name = "box";
  box.materials = {1};
  box.mesh = make_box(0.4f);
  box.world_from_object[3] = glm::vec4(0.3f, 0.4f, 0.2f, 1.0f);
  s.objects.push_back(std::move(box));
  Light point{PointLight{{-1.0f, 2.0f, 1.0f}}};
  point.color = Rgb(0.5f);
  Light spot{SpotLight{{1.2f, 2.5f, 0.5f}, glm::normalize(glm::vec3(-0.5f, -1.0f, -0.2f)), 30.0f, 4.0f}};
  spot.color = Rgb(0.6f, 0.5f, 0.4f);
  Light sun{DirectionalLight{glm::normalize(glm::vec3(0.3f, -1.0f, -0.4f))}};
  sun.color = Rgb(0.2f);
  s.lights = {point, spot, sun};
  s.camera.world_from_camera = look_at_matrix({0.0f, 3.0f, 3.5f}, {0.0f, 0.0f, 0.0f}, {0, 1, 0});
  s.camera.fov_y = 50.0f;
  s.camera.width = 96;
  s.camera.height = 72;
  return s;
}

struct Difference {
  float worst = 0.0f;
  int over = 0;  // pixels more than 1/255 apart in some channel
};

Difference compare(const Image& a, const Image& b) {
  Difference d;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const glm::vec4 e = glm::abs(a.at(x, y) - b.at(x, y));
      const float m = std::max({e.x, e.y, e.z, e.w});
      d.worst = std::max(d.worst, m);
      d.over += m > 1.0f / 255.0f;
    }
  return d;
}

void expect_two_pass_equals_ray_tracer(const Scene& scene) {
  const SceneGeometry geometry = build_scene_geometry(scene, NormalWeighting::equal);
  Progress progress;
  RadiosityRenderer radiosity;
  const Image two_pass = radiosity.render(scene, geometry, progress);
  RayTracer tracer;
  const Image traced = tracer.render(scene, geometry, progress);
  const Difference d = compare(two_pass, traced);
  std::printf("two-pass vs ray tracer: worst %.5f (%.2f/255), %d pixels over 1/255; %llu feelers\n", d.worst,
              255.0 * d.worst, d.over, static_cast<unsigned long long>(radiosity.stats().render_feelers));
  EXPECT_EQ(d.over, 0);
  EXPECT_GT(radiosity.stats().render_feelers, 0u);
}

TEST(RadiosityTwoPass, FloorOnlyEqualsTheRayTracersDiffuseImage) {
  const Scene scene = floor_only_scene();
  ASSERT_EQ(scene.render.radiosity.display, RadiosityDisplay::two_pass) << "two_pass is the default";
  expect_two_pass_equals_ray_tracer(scene);
}

TEST(RadiosityTwoPass, FloorOnlyEqualsTheRayTracerWithAnAreaLightAndSamples) {
  Scene scene = floor_only_scene();
  scene.lights[0].area = LightArea{LightArea::Shape::rectangle, {0.6f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.6f}};
  scene.render.samples = 4;
  expect_two_pass_equals_ray_tracer(scene);
}

// The seed's display is still there and shows the lamps' light only
// through the mesh: it differs from the ray tracer at the shadow edges.
TEST(RadiosityTwoPass, GouraudDisplayIsStillSelectable) {
  Scene scene = floor_only_scene();
  scene.render.radiosity.display = RadiosityDisplay::gouraud;
  const SceneGeometry geometry = build_scene_geometry(scene, NormalWeighting::equal);
  Progress progress;
  RadiosityRenderer radiosity;
  const Image gouraud = radiosity.render(scene, geometry, progress);
  EXPECT_EQ(radiosity.stats().render_feelers, 0u);
  RayTracer tracer;
  const Difference d = compare(gouraud, tracer.render(scene, geometry, progress));
  std::printf("gouraud vs ray tracer: worst %.4f, %d pixels over 1/255\n", d.worst, d.over);
  EXPECT_GT(d.over, 0);
}

// With interreflection the two-pass image adds the solution's indirect
// light: brighter than the direct light alone where black surfaces become
// grey, and no pixel darker.
TEST(RadiosityTwoPass, IndirectLightAddsToTheDirect) {
  Scene scene = floor_only_scene();
  const SceneGeometry geometry = build_scene_geometry(scene, NormalWeighting::equal);
  Progress progress;
  RayTracer tracer;
  const Image direct = tracer.render(scene, geometry, progress);
  scene.materials[1].kd = Rgb(0.5f);
  RadiosityRenderer radiosity;
  const Image both = radiosity.render(scene, geometry, progress);
  int brighter = 0;
  for (int y = 0; y < both.height; ++y)
    for (int x = 0; x < both.width; ++x) {
      const glm::vec4 d = both.at(x, y) - direct.at(x, y);
      EXPECT_GE(std::min({d.x, d.y, d.z}), -1.0f / 255.0f) << x << ", " << y;
      brighter += d.x > 2.0f / 255.0f;
    }
  EXPECT_GT(brighter, both.width * both.height / 4);
}

}  // namespace
}  // namespace illum
