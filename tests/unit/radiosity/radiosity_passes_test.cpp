// Radiosity's render passes (issue 15 part 1, through the two-pass display of
// issue 13): emission, direct, indirect and background partition the
// unclamped image, and each holds what its name says on the Cornell box,
// whose only light is its emitting ceiling patch.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "core/base/render_passes.h"
#include "core/geometry/camera_model.h"
#include "core/geometry/scene_geometry.h"
#include "core/radiosity/radiosity_renderer.h"
#include "core/scene/scene_io.h"
#include "core/util/error.h"

namespace illum {
namespace {

Scene small_cornell_box() {
  Scene scene = read_scene_file(std::string(ILLUM_SOURCE_DIR) + "/tests/scenes/cornell_box.json");
  scene.camera.width = scene.camera.height = 48;
  return scene;
}

Rgb pass_at(const PassBuffers& passes, Pass pass, int x, int y) {
  const PassBuffer* b = passes.find(pass);
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * passes.width + x);
  return Rgb(b->values[i], b->values[i + 1], b->values[i + 2]);
}

TEST(RadiosityPasses, EmissionDirectIndirectAndBackgroundSumToTheImage) {
  const Scene scene = small_cornell_box();
  const SceneGeometry geometry = build_scene_geometry(scene, NormalWeighting::equal);
  RadiosityRenderer renderer;
  Progress progress;
  const Image plain = renderer.render(scene, geometry, progress);
  RenderRequest request;
  request.passes = method_passes(Method::radiosity);
  PassBuffers passes;
  const Image image = renderer.render_passes(scene, geometry, request, passes, progress);
  ASSERT_EQ(passes.buffers.size(), 4u);
  int compared = 0, lamp = 0, ceiling_direct = 0, floor_lit = 0;
  const CameraModel camera(scene.camera, scene.camera.width, scene.camera.height);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      EXPECT_EQ(image.at(x, y), plain.at(x, y)) << "passes change the image at " << x << ", " << y;
      const Rgb sum = pass_at(passes, Pass::emission, x, y) + pass_at(passes, Pass::direct, x, y) +
                      pass_at(passes, Pass::indirect, x, y) + pass_at(passes, Pass::background, x, y);
      const glm::vec3 shown(image.at(x, y));
      if (glm::all(glm::lessThan(sum, Rgb(0.999f)))) {  // not clamped
        ++compared;
        EXPECT_NEAR(sum.x, shown.x, 1e-5f) << x << ", " << y;
        EXPECT_NEAR(sum.z, shown.z, 1e-5f) << x << ", " << y;
      }
      lamp += pass_at(passes, Pass::emission, x, y).x > 0.0f;
      // The ceiling lies behind the lamp's plane: no direct light reaches it.
      const Ray ray = camera.primary_ray(x + 0.5f, y + 0.5f);
      const float t = ray.direction.y > 0.0f ? (548.8f - ray.origin.y) / ray.direction.y : -1.0f;
      const glm::vec3 p = ray.origin + t * ray.direction;
      const bool ceiling = t > 0.0f && p.x > 10.0f && p.x < 546.0f && p.z > 10.0f && p.z < 549.0f &&
                           !(p.x > 203.0f && p.x < 353.0f && p.z > 217.0f && p.z < 342.0f);
      if (ceiling) ceiling_direct += pass_at(passes, Pass::direct, x, y).x > 0.0f;
      if (y == image.height - 3 && x == image.width / 4) floor_lit = pass_at(passes, Pass::direct, x, y).x > 0.05f;
    }
  EXPECT_GT(compared, 1500);
  EXPECT_GT(lamp, 4) << "the lamp's pixels hold its emission";
  EXPECT_EQ(ceiling_direct, 0);
  EXPECT_EQ(floor_lit, 1) << "the floor in front is lit directly";
}

TEST(RadiosityPasses, GouraudDisplayRefusesPassesNamingTheSetting) {
  Scene scene = small_cornell_box();
  scene.render.radiosity.display = RadiosityDisplay::gouraud;
  const SceneGeometry geometry = build_scene_geometry(scene, NormalWeighting::equal);
  RadiosityRenderer renderer;
  Progress progress;
  RenderRequest request;
  request.passes = {Pass::indirect};
  PassBuffers passes;
  try {
    renderer.render_passes(scene, geometry, request, passes, progress);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("render.radiosity.display"), std::string::npos) << e.what();
  }
  request.passes = {Pass::depth};
  scene.render.radiosity.display = RadiosityDisplay::two_pass;
  EXPECT_THROW(renderer.render_passes(scene, geometry, request, passes, progress), Error);
}

}  // namespace
}  // namespace illum
