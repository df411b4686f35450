#pragma once
// A scene with instances and the same scene with every instance written as
// its own copy of the mesh: the pair the instancing tests hold against each
// other (a renderer must not tell them apart).
#include <cmath>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "core/scene/look_at.h"
#include "core/scene/primitives.h"
#include "core/scene/scene.h"

namespace illum::test_support {

// A floor (its own mesh), a torus shared by five instances (rotated, scaled
// non-uniformly, one mirrored) in two materials, a sphere shared by two,
// one ball glass, lit by a point light; `method` and 160 x 120 pixels.
inline Scene instanced_scene(Method method = Method::raytrace) {
  Scene s;
  s.camera.world_from_camera = look_at_matrix({0.0f, -7.0f, 4.5f}, {0.0f, 0.0f, 0.3f}, {0.0f, 0.0f, 1.0f});
  s.camera.width = 160;
  s.camera.height = 120;
  s.ambient = Rgb(0.1f);
  s.render.method = method;
  s.render.shading = Shading::phong;
  const auto material = [](const char* name, Rgb kd, Rgb ks, float n) {
    Material m;
    m.name = name;
    m.kd = kd;
    m.ks = ks;
    m.n = n;
    return m;
  };
  const Material floor = material("floor", {0.6f, 0.6f, 0.5f}, Rgb(0.0f), 1.0f);
  const Material red = material("red", {0.8f, 0.1f, 0.1f}, Rgb(0.5f), 30.0f);
  Material blue = material("blue", {0.1f, 0.2f, 0.8f}, Rgb(0.3f), 10.0f);
  blue.reflect = Rgb(0.3f);
  Material glass = material("glass", Rgb(0.05f), Rgb(0.6f), 80.0f);
  glass.reflect = Rgb(0.1f);
  glass.transmit = 0.85f;
  glass.ior = 1.5f;
  glass.tint = {0.9f, 1.0f, 0.9f};
  glass.fresnel = true;
  s.materials = {floor, red, blue, glass};
  Light light;
  light.kind = PointLight{{2.0f, -3.0f, 6.0f}};
  s.lights.push_back(light);
  Object ground;
  ground.name = "ground";
  ground.materials = {0};
  ground.mesh = make_grid(4, 4, 10.0f, 10.0f);
  s.objects.push_back(ground);
  s.meshes.push_back({"torus", make_torus(24, 12, 0.6f, 0.2f)});
  s.meshes.push_back({"ball", make_uv_sphere(16, 8, 0.4f)});
  for (int i = 0; i < 5; ++i) {
    glm::mat4 m = glm::translate(glm::mat4(1.0f), {-3.0f + 1.5f * static_cast<float>(i), 0.5f * static_cast<float>(i % 2), 0.5f});
    m = glm::rotate(m, 0.6f * static_cast<float>(i), glm::normalize(glm::vec3(1.0f, 0.5f, 0.2f)));
    m = glm::scale(m, {1.0f, 0.7f + 0.1f * static_cast<float>(i), i == 3 ? -1.0f : 1.0f});
    Object o;
    o.name = "torus." + std::to_string(i);
    o.materials = {i % 2 == 0 ? 1u : 2u};
    o.world_from_object = m;
    o.instance_of = 0;
    s.objects.push_back(o);
  }
  for (int i = 0; i < 2; ++i) {
    // ball.1 is glass: shadow feelers pass through an instance.
    Object o;
    o.name = "ball." + std::to_string(i);
    o.materials = {i == 0 ? 2u : 3u};
    o.world_from_object = glm::translate(glm::mat4(1.0f), {-1.0f + 2.5f * static_cast<float>(i), 1.8f, 0.4f});
    o.instance_of = 1;
    s.objects.push_back(o);
  }
  return s;
}

// The same scene with each instance's mesh copied into it.
inline Scene flattened_copy(const Scene& scene) {
  Scene s = scene;
  for (Object& o : s.objects) {
    if (!o.instance_of) continue;
    o.mesh = scene.meshes[*o.instance_of].mesh;
    o.instance_of.reset();
  }
  s.meshes.clear();
  return s;
}

}  // namespace illum::test_support
