#pragma once
// Scene pieces the radiosity tests share.
#include <string>

#include "core/scene/scene.h"

namespace illum {

// A quad (p0, p1, p2, p3 counter-clockwise from its front) as one object.
inline Object quad_object(const std::string& name, std::uint32_t material, glm::vec3 p0, glm::vec3 p1, glm::vec3 p2,
                          glm::vec3 p3) {
  Object o;
  o.name = name;
  o.materials = {material};
  o.mesh.positions = {p0, p1, p2, p3};
  o.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  return o;
}

}  // namespace illum
