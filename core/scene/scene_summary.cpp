// summarize_scene / format_summary: what `illum info` prints.
#include <algorithm>
#include <cstdio>
#include <limits>
#include <string>

#include "core/scene/scene_detail.h"
#include "core/scene/scene_io.h"

namespace illum {

SceneSummary summarize_scene(const Scene& scene) {
  SceneSummary s;
  s.objects = scene.objects.size();
  s.materials = scene.materials.size();
  s.lights = scene.lights.size();
  constexpr float big = std::numeric_limits<float>::max();
  glm::vec3 lo(big), hi(-big);
  for (const Object& object : scene.objects) {
    s.vertices += object.mesh.positions.size();
    s.triangles += object.mesh.triangles.size();
    // World bounds: every vertex through world_from_object (an affine map, so
    // the w row is not needed).
    const glm::mat4& m = object.world_from_object;
    const glm::mat3 a(m);
    const glm::vec3 t(m[3]);
    for (const glm::vec3& p : object.mesh.positions) {
      const glm::vec3 w = a * p + t;
      lo = glm::min(lo, w);
      hi = glm::max(hi, w);
    }
  }
  if (s.vertices > 0) {
    s.bounds_min = lo;
    s.bounds_max = hi;
  }
  return s;
}

std::string format_summary(const SceneSummary& summary) {
  using scene_detail::format_number;
  auto vec = [](const glm::vec3& v) {
    return "[" + format_number(v.x) + ", " + format_number(v.y) + ", " + format_number(v.z) + "]";
  };
  std::string out;
  out += "objects:   " + std::to_string(summary.objects) + "\n";
  out += "materials: " + std::to_string(summary.materials) + "\n";
  out += "lights:    " + std::to_string(summary.lights) + "\n";
  out += "vertices:  " + std::to_string(summary.vertices) + "\n";
  out += "triangles: " + std::to_string(summary.triangles) + "\n";
  out += "bounds:    ";
  out += summary.vertices > 0 ? vec(summary.bounds_min) + " to " + vec(summary.bounds_max) : "(no geometry)";
  out += "\n";
  return out;
}

}  // namespace illum
