#include "core/scene/default_scene.h"

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "core/scene/primitives.h"

namespace illum {
namespace {

Material material(const char* name, Rgb kd, Rgb ks, float n) {
  Material m;
  m.name = name;
  m.kd = kd;
  m.ks = ks;
  m.n = n;
  return m;
}

}  // namespace

Scene make_default_scene() {
  Scene scene;
  scene.camera.world_from_camera = glm::inverse(
      glm::lookAt(glm::vec3(0.0f, -7.0f, 3.2f), glm::vec3(0.0f, 0.0f, 0.8f), glm::vec3(0.0f, 0.0f, 1.0f)));
  scene.camera.fov_y = 40.0f;
  scene.camera.width = 640;
  scene.camera.height = 480;
  scene.ambient = Rgb(0.15f);
  scene.background = Rgb(0.05f, 0.06f, 0.09f);

  scene.materials = {
      material("polished_red", {0.75f, 0.12f, 0.10f}, Rgb(0.6f), 80.0f),
      material("satin_gold", {0.80f, 0.62f, 0.20f}, Rgb(0.35f), 12.0f),
      material("matte_blue", {0.20f, 0.35f, 0.75f}, Rgb(0.0f), 1.0f),
      material("floor", {0.70f, 0.70f, 0.68f}, Rgb(0.05f), 4.0f),
  };
  scene.materials[3].reflect = Rgb(0.25f);  // a faint reflection under ray tracing

  Light key;
  key.kind = PointLight{{-4.0f, -5.0f, 6.0f}};
  key.color = Rgb(0.75f);
  Light spot;
  spot.kind = SpotLight{{3.5f, -2.5f, 5.0f}, glm::normalize(glm::vec3(-3.2f, 2.5f, -5.0f)), 28.0f, 8.0f};
  spot.color = Rgb(0.55f, 0.55f, 0.5f);
  spot.ambient = Rgb(0.05f);
  spot.attenuation = {1.0f, 0.02f, 0.0f};
  scene.lights = {key, spot};

  auto add = [&](const char* name, Mesh mesh, std::uint32_t mat, glm::mat4 transform) {
    Object o;
    o.name = name;
    o.materials = {mat};
    o.mesh = std::move(mesh);
    o.world_from_object = transform;
    scene.objects.push_back(std::move(o));
  };
  add("sphere", make_uv_sphere(48, 24, 1.0f), 0, glm::translate(glm::mat4(1.0f), {-1.3f, 0.2f, 1.0f}));
  add("ring", make_torus(48, 16, 0.75f, 0.28f), 1,
      glm::rotate(glm::translate(glm::mat4(1.0f), {1.4f, 0.6f, 0.9f}), glm::radians(70.0f), {1.0f, 0.2f, 0.0f}));
  add("box", make_box(0.45f), 2,
      glm::rotate(glm::translate(glm::mat4(1.0f), {0.4f, -1.4f, 0.45f}), glm::radians(25.0f), {0.0f, 0.0f, 1.0f}));
  add("floor", make_grid(1, 1, 10.0f, 10.0f), 3, glm::mat4(1.0f));
  scene.render.shading = Shading::phong;
  return scene;
}

}  // namespace illum
