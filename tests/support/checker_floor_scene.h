#pragma once
// The checkerboard floor receding to the horizon of issue 14's "texture
// filtering" Must show, shared by its test (tests/unit/raster/
// texture_filtering_test.cpp) and its benchmark (tests/bench/texture_bench.cpp).
#include <filesystem>

#include <glm/glm.hpp>

#include "core/image/image.h"
#include "core/scene/look_at.h"
#include "core/scene/scene.h"

namespace illum {

// A 256 x 256 image of 2 x 2 squares (linear 0.8 and 0.05), tiled 100 x 100
// times over a 400 x 400 floor, seen from 1.5 above it.
inline Scene checker_floor_scene(const std::filesystem::path& texture, int width, int height, Shading shading) {
  Image checker(256, 256);
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x)
      checker.at(x, y) = glm::vec4(glm::vec3(((x / 128 + y / 128) % 2 == 0) ? 0.8f : 0.05f), 1.0f);
  write_image(texture, checker);  // a 16-bit sRGB-encoded PNG, read back as "srgb"
  Scene s;
  s.camera.world_from_camera = look_at_matrix({0, -10, 1.5f}, {0, 0, 1.0f}, {0, 0, 1});
  s.camera.width = width;
  s.camera.height = height;
  s.camera.far = 1000.0f;
  s.ambient = Rgb(0.2f);
  Material floor;
  floor.name = "floor";
  floor.kd = Rgb(1.0f);
  floor.kd_texture = TextureRef{texture.string(), TextureRef::ColorSpace::srgb, TextureRef::Wrap::repeat};
  s.materials = {floor};
  Light sun;
  sun.kind = DirectionalLight{glm::normalize(glm::vec3(0.3f, 0.5f, -1.0f))};
  sun.color = Rgb(0.8f);
  s.lights = {sun};
  // The far floor's mean colour, so the horizon's edge is not what differs.
  s.background = Rgb(0.425f * (0.2f + 0.8f * 0.8f));
  const float e = 200.0f, r = 100.0f;
  Object o;
  o.name = "floor";
  o.materials = {0};
  o.mesh.positions = {{-e, -e, 0}, {e, -e, 0}, {e, e, 0}, {-e, e, 0}};
  o.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  o.mesh.uvs = {{0, 0}, {r, 0}, {r, r}, {0, 0}, {r, r}, {0, r}};
  s.objects = {o};
  s.render.shading = shading;
  return s;
}

}  // namespace illum
