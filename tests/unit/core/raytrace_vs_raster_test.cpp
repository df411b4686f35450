// The raster (Phong shading, per-pixel model) and ray-traced images of a
// scene without reflection, transmission or shadowing objects agree to
// within 1/255 per pixel away from silhouettes (issue 4): both take the
// pixel-centre rays of the same CameraModel, shade with the same
// Illumination and interpolated normals, and clamp the same way.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "core/render/session.h"
#include "core/scene/look_at.h"
#include "core/scene/primitives.h"

namespace illum {
namespace {

Scene agreement_scene(Model model) {
  Scene s;
  s.render.model = model;
  s.render.shading = Shading::phong;
  s.ambient = Rgb(0.1f, 0.12f, 0.15f);
  s.background = Rgb(0.0f, 0.0f, 0.2f);
  Material red;
  red.name = "red";
  red.kd = Rgb(0.7f, 0.2f, 0.1f);
  red.ks = Rgb(0.5f);
  red.n = 30.0f;
  Material blue;
  blue.name = "blue";
  blue.kd = Rgb(0.1f, 0.3f, 0.8f);
  blue.ks = Rgb(0.2f);
  blue.n = 8.0f;
  s.materials = {red, blue};

  Object sphere;
  sphere.name = "sphere";
  sphere.materials = {0};
  sphere.mesh = make_uv_sphere(96, 48, 1.0f);
  sphere.world_from_object[3] = glm::vec4(-1.3f, 0.0f, 0.0f, 1.0f);
  Object box;
  box.name = "box";
  box.materials = {1};
  box.mesh = make_box(0.7f);
  box.world_from_object = glm::mat4(glm::vec4(0.8f, 0.6f, 0.0f, 0.0f), glm::vec4(-0.6f, 0.8f, 0.0f, 0.0f),
                                    glm::vec4(0.0f, 0.0f, 1.0f, 0.0f), glm::vec4(1.4f, 0.3f, 0.0f, 1.0f));
  s.objects = {sphere, box};

  // A light beside the camera: every lit point sees it unobstructed (the
  // objects are convex and do not shadow each other), and the terminator,
  // where geometric and interpolated normals disagree about the light's
  // side, lies at the silhouette.
  Light lamp;
  lamp.kind = PointLight{{5.0f, -7.0f, 3.0f}};
  lamp.color = Rgb(0.9f);
  lamp.ambient = Rgb(0.05f);
  lamp.attenuation = {1.0f, 0.01f, 0.0f};
  Light sun;
  sun.kind = DirectionalLight{glm::normalize(glm::vec3(-0.4f, 1.0f, -0.5f))};
  sun.color = Rgb(0.3f);
  s.lights = {lamp, sun};

  s.camera.world_from_camera = look_at_matrix({4.0f, -8.0f, 2.5f}, {0.0f, 0.0f, 0.0f}, {0, 0, 1});
  s.camera.fov_y = 30.0f;
  s.camera.width = 160;
  s.camera.height = 100;
  return s;
}

void expect_agreement(Model model) {
  const Scene scene = agreement_scene(model);
  Session session(scene);
  Progress progress;
  RenderOverrides raster, raytrace;
  raster.method = Method::raster;
  raytrace.method = Method::raytrace;
  const Image a = session.render(raster, progress);
  const Image b = session.render(raytrace, progress);
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);

  // A pixel is away from silhouettes when it and its 8 neighbours are
  // covered in both images and the neighbourhood shows one object (the
  // ray-traced image's colours differ by far more between the two objects).
  auto interior = [&](int x, int y) {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int u = x + dx, v = y + dy;
        if (u < 0 || v < 0 || u >= a.width || v >= a.height) return false;
        if (a.at(u, v).a != 1.0f || b.at(u, v).a != 1.0f) return false;
        const bool red_here = b.at(x, y).r > b.at(x, y).b, red_there = b.at(u, v).r > b.at(u, v).b;
        if (red_here != red_there) return false;
      }
    return true;
  };

  int compared = 0, worst_x = -1, worst_y = -1;
  float worst = 0.0f;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      // Coverage itself agrees everywhere but on silhouette pixels.
      if (!interior(x, y)) continue;
      ++compared;
      for (int c = 0; c < 3; ++c) {
        const float d = std::fabs(a.at(x, y)[c] - b.at(x, y)[c]);
        if (d > worst) {
          worst = d;
          worst_x = x;
          worst_y = y;
        }
      }
    }
  EXPECT_GT(compared, 2000);
  ::testing::Test::RecordProperty("compared_pixels", compared);
  EXPECT_LE(worst, 1.0f / 255.0f) << model_name(model) << ": worst pixel (" << worst_x << ", " << worst_y << ")";
}

TEST(RaytraceVsRaster, PhongModelImagesAgreeWithinOneLevel) { expect_agreement(Model::phong); }

TEST(RaytraceVsRaster, OpenGLModelImagesAgreeWithinOneLevel) { expect_agreement(Model::opengl); }

}  // namespace
}  // namespace illum
