#include "core/geometry/scene_geometry.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "core/geometry/normals.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"

namespace illum {
namespace {

glm::mat3 checked_normal_matrix(const glm::mat4& world_from_object, std::size_t object_index) {
  const float det = glm::determinant(glm::mat3(world_from_object));
  if (!(std::abs(det) > 0.0f) || !std::isfinite(det))
    throw Error(Status::invalid_argument, "objects[" + std::to_string(object_index) + "].transform",
                "is singular (determinant " + std::to_string(det) + "): normals cannot be transformed");
  return normal_matrix(world_from_object);
}

// GL_RESCALE_NORMAL's factor f = 1/sqrt(m31^2 + m32^2 + m33^2), m being the
// inverse of the modelview's upper 3x3 (OpenGL 2.1 section 2.11.3). The
// modelview is camera_from_world * world_from_object; with a rigid view the
// eye-space normal f R A^-T n is, in world space, f A^-T n.
float rescale_factor(const Scene& scene, const glm::mat4& world_from_object) {
  const glm::mat3 modelview = glm::mat3(glm::inverse(scene.camera.world_from_camera)) * glm::mat3(world_from_object);
  const glm::mat3 inv = glm::inverse(modelview);
  return 1.0f / std::sqrt(inv[0][2] * inv[0][2] + inv[1][2] * inv[1][2] + inv[2][2] * inv[2][2]);
}

// Transforms object i's vertices into geometry's arrays starting at `first`.
void transform_object(SceneGeometry& g, const Scene& scene, std::size_t object_index, std::size_t first,
                      NormalWeighting weighting, const Progress* progress) {
  const Object& object = scene.objects[object_index];
  const Mesh& mesh = object.mesh;
  const glm::mat4& m = object.world_from_object;
  const glm::mat3 n_matrix = checked_normal_matrix(m, object_index);
  const bool rescale = geometry_depends_on_camera(scene.render);
  const float f = rescale ? rescale_factor(scene, m) : 1.0f;
  std::vector<glm::vec3> computed;
  const std::vector<glm::vec3>* normals = &mesh.normals;
  if (mesh.normals.empty()) {
    computed = compute_vertex_normals(mesh.positions, mesh.triangles, weighting, progress);
    normals = &computed;
  }
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    if (progress && (v & 0xffff) == 0) progress->check_cancelled();
    g.positions[first + v] = glm::vec3(m * glm::vec4(mesh.positions[v], 1.0f));
    // A^-T n, renormalized: the seed's "Vertex Normal Vectors" (or rescaled).
    const glm::vec3 n = n_matrix * (*normals)[v];
    const float len = glm::length(n);
    if (rescale)
      g.normals[first + v] = f * n;
    else
      g.normals[first + v] = len > 0.0f ? n / len : glm::vec3(0.0f, 0.0f, 1.0f);
  }
}

void update_bounds(SceneGeometry& g) {
  if (g.positions.empty()) {
    g.bounds_min = g.bounds_max = glm::vec3(0.0f);
    return;
  }
  g.bounds_min = g.bounds_max = g.positions[0];
  for (const glm::vec3& p : g.positions) {
    g.bounds_min = glm::min(g.bounds_min, p);
    g.bounds_max = glm::max(g.bounds_max, p);
  }
}

// World face normal: the cross product of the world edges, flipped when the
// transform mirrors (negative determinant) so it agrees with A^-T n.
void compute_face_normals(SceneGeometry& g, const Scene& scene) {
  for (std::size_t t = 0; t < g.triangles.size(); ++t) {
    const glm::uvec3 tri = g.triangles[t];
    glm::vec3 n = triangle_normal(g.positions[tri.x], g.positions[tri.y], g.positions[tri.z]);
    const Object& object = scene.objects[g.triangle_object[t]];
    if (glm::determinant(glm::mat3(object.world_from_object)) < 0.0f) n = -n;
    if (n == glm::vec3(0.0f)) n = g.normals[tri.x];  // degenerate after transform only
    g.face_normals[t] = n;
  }
}

}  // namespace

std::uint64_t next_geometry_generation() {
  static std::atomic<std::uint64_t> last{0};
  return last.fetch_add(1, std::memory_order_relaxed) + 1;
}

SceneGeometry build_scene_geometry(const Scene& scene, NormalWeighting weighting, Progress* progress) {
  SceneGeometry g;
  g.generation = next_geometry_generation();
  std::size_t vertex_count = 0, triangle_count = 0;
  for (const Object& o : scene.objects) {
    vertex_count += o.mesh.positions.size();
    triangle_count += o.mesh.triangles.size();
  }
  check_memory(vertex_count, 2 * sizeof(glm::vec3), "objects", "world-space vertices");
  check_memory(triangle_count, sizeof(glm::uvec3) + sizeof(glm::vec3) + 3 * sizeof(std::uint32_t), "objects",
               "world-space triangles");
  g.positions.resize(vertex_count);
  g.normals.resize(vertex_count);
  g.triangles.reserve(triangle_count);
  g.triangle_material.reserve(triangle_count);
  g.triangle_object.reserve(triangle_count);
  g.triangle_source.reserve(triangle_count);
  g.object_first_vertex.reserve(scene.objects.size() + 1);
  const bool any_uvs =
      std::any_of(scene.objects.begin(), scene.objects.end(), [](const Object& o) { return !o.mesh.uvs.empty(); });
  if (any_uvs) {
    check_memory(triangle_count, 3 * sizeof(glm::vec2), "objects", "texture coordinates");
    g.corner_uvs.reserve(3 * triangle_count);
  }

  std::size_t first = 0;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (progress) {
      progress->check_cancelled();
      progress->report(static_cast<double>(i) / static_cast<double>(scene.objects.size()));
    }
    const Object& object = scene.objects[i];
    const Mesh& mesh = object.mesh;
    g.object_first_vertex.push_back(static_cast<std::uint32_t>(first));
    transform_object(g, scene, i, first, weighting, progress);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      // One object may hold millions of triangles: poll inside it too, so a
      // cancel is honoured within 100 ms (the preamble).
      if (progress && (t & 0xffff) == 0xffff) progress->check_cancelled();
      const glm::uvec3 tri = mesh.triangles[t];
      // Zero-area triangles are skipped (and counted), never a NaN normal.
      if (is_degenerate(mesh.positions[tri.x], mesh.positions[tri.y], mesh.positions[tri.z])) {
        ++g.degenerate_triangles;
        continue;
      }
      const std::uint32_t slot = mesh.material_indices.empty() ? 0u : mesh.material_indices[t];
      g.triangles.push_back(tri + glm::uvec3(static_cast<std::uint32_t>(first)));
      g.triangle_material.push_back(object.materials.at(slot));
      g.triangle_object.push_back(static_cast<std::uint32_t>(i));
      g.triangle_source.push_back(static_cast<std::uint32_t>(t));
      if (any_uvs) {
        for (std::size_t k = 0; k < 3; ++k)
          g.corner_uvs.push_back(mesh.uvs.empty() ? glm::vec2(0.0f) : mesh.uvs[3 * t + k]);
      }
    }
    first += mesh.positions.size();
  }
  g.object_first_vertex.push_back(static_cast<std::uint32_t>(first));
  if (progress) progress->check_cancelled();
  g.face_normals.resize(g.triangles.size());
  compute_face_normals(g, scene);
  update_bounds(g);
  return g;
}

void update_object_transform(SceneGeometry& g, const Scene& scene, std::size_t object_index) {
  g.generation = next_geometry_generation();
  transform_object(g, scene, object_index, g.object_first_vertex[object_index],
                   scene.render.normal_weighting, nullptr);
  compute_face_normals(g, scene);
  update_bounds(g);
}

}  // namespace illum
