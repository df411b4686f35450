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
  s.shared_meshes = scene.meshes.size();
  for (const SharedMesh& shared : scene.meshes) s.stored_triangles += shared.mesh.triangles.size();
  for (const Object& object : scene.objects) {
    const Mesh& mesh = object_mesh(scene, object);
    s.vertices += mesh.positions.size();
    s.triangles += mesh.triangles.size();
    if (object.instance_of)
      ++s.instances;
    else
      s.stored_triangles += mesh.triangles.size();
    // World bounds: every vertex through world_from_object (an affine map, so
    // the w row is not needed).
    const glm::mat4& m = object.world_from_object;
    const glm::mat3 a(m);
    const glm::vec3 t(m[3]);
    for (const glm::vec3& p : mesh.positions) {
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
  // Instancing (extension): the triangles above are those in the picture,
  // every instance counted; the file stores each shared mesh once.
  if (summary.shared_meshes > 0) {
    out += "instances: " + std::to_string(summary.instances) + " of " + std::to_string(summary.shared_meshes) +
           " shared mesh" + (summary.shared_meshes == 1 ? "" : "es") + "\n";
    out += "stored:    " + std::to_string(summary.stored_triangles) + " triangles\n";
  }
  out += "bounds:    ";
  out += summary.vertices > 0 ? vec(summary.bounds_min) + " to " + vec(summary.bounds_max) : "(no geometry)";
  out += "\n";
  return out;
}

}  // namespace illum
