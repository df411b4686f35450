#include "core/geometry/scene_geometry.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <string>
#include <tuple>

#include <sys/mman.h>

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

using Placement = ObjectPlacement;

Placement placement(const Scene& scene, std::size_t object_index) {
  Placement p;
  p.world_from_object = scene.objects[object_index].world_from_object;
  p.normal_matrix = checked_normal_matrix(p.world_from_object, object_index);
  p.rescaled = geometry_depends_on_camera(scene.render);
  p.rescale = p.rescaled ? rescale_factor(scene, p.world_from_object) : 1.0f;
  p.mirrored = glm::determinant(glm::mat3(p.world_from_object)) < 0.0f;
  return p;
}

const Placement& placement(const InstanceGeometry& i) { return i.placement; }

// The mesh's vertex normals: given, or computed with `weighting` into
// `computed`. The given ones are read where they are (copying them was 8 %
// of a 1M-triangle render's page faults).
const std::vector<glm::vec3>& object_normals(const Mesh& mesh, NormalWeighting weighting, const Progress* progress,
                                             std::vector<glm::vec3>& computed) {
  if (!mesh.normals.empty()) return mesh.normals;
  computed = compute_vertex_normals(mesh.positions, mesh.triangles, weighting, progress);
  return computed;
}

// Positions and normals of one object's vertices, through `place`, into the
// arrays starting at `first`.
void place_vertices(SceneGeometry& g, std::size_t first, const std::vector<glm::vec3>& positions,
                    const std::vector<glm::vec3>& normals, const Placement& place, const Progress* progress) {
  for (std::size_t v = 0; v < positions.size(); ++v) {
    if (progress && (v & 0xffff) == 0) progress->check_cancelled();
    g.positions[first + v] = place.position(positions[v]);
    g.normals[first + v] = place.normal(normals[v]);
  }
}

void update_bounds(SceneGeometry& g) {
  bool any = !g.positions.empty();
  glm::vec3 lo = any ? g.positions[0] : glm::vec3(0.0f), hi = lo;
  for (const glm::vec3& p : g.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  // Instances: every vertex placed as flattening would place it, so the
  // bounds (and what depends on them, the ray offsets) are the flattened
  // geometry's.
  for (const InstanceGeometry& instance : g.instances) {
    const Placement& place = placement(instance);
    for (const glm::vec3& q : g.meshes[instance.mesh].positions) {
      const glm::vec3 p = place.position(q);
      if (!any) lo = hi = p;
      any = true;
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  }
  g.bounds_min = lo;
  g.bounds_max = hi;
}

void compute_face_normals(SceneGeometry& g, const std::vector<Placement>& by_object) {
  for (std::size_t t = 0; t < g.triangles.size(); ++t) {
    const glm::uvec3 tri = g.triangles[t];
    g.face_normals[t] = by_object[g.triangle_object[t]].face_normal(
        {g.positions[tri.x], g.positions[tri.y], g.positions[tri.z]}, g.normals[tri.x]);
  }
}

// Zero-area triangles are skipped (and counted), never a NaN normal:
// calls keep(t) for every other triangle of the mesh, in order.
template <class Keep>
std::size_t for_each_kept_triangle(const Mesh& mesh, const Progress* progress, Keep keep) {
  std::size_t degenerate = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    // One object may hold millions of triangles: poll inside it too, so a
    // cancel is honoured within 100 ms (the preamble).
    if (progress && (t & 0xffff) == 0xffff) progress->check_cancelled();
    const glm::uvec3 tri = mesh.triangles[t];
    if (is_degenerate(mesh.positions[tri.x], mesh.positions[tri.y], mesh.positions[tri.z]))
      ++degenerate;
    else
      keep(t);
  }
  return degenerate;
}

MeshGeometry build_mesh_geometry(const Mesh& mesh, NormalWeighting weighting, const Progress* progress) {
  MeshGeometry m;
  m.positions = mesh.positions;
  std::vector<glm::vec3> computed;
  m.normals = object_normals(mesh, weighting, progress, computed);
  m.triangles.reserve(mesh.triangles.size());
  m.triangle_slot.reserve(mesh.triangles.size());
  m.triangle_source.reserve(mesh.triangles.size());
  m.degenerate_triangles = for_each_kept_triangle(mesh, progress, [&](std::size_t t) {
    m.triangles.push_back(mesh.triangles[t]);
    m.triangle_slot.push_back(mesh.material_indices.empty() ? 0u : mesh.material_indices[t]);
    m.triangle_source.push_back(static_cast<std::uint32_t>(t));
    if (!mesh.uvs.empty())
      for (std::size_t k = 0; k < 3; ++k) m.corner_uvs.push_back(mesh.uvs[3 * t + k]);
  });
  return m;
}

InstanceGeometry build_instance(const Scene& scene, std::size_t object_index) {
  const Object& object = scene.objects[object_index];
  if (*object.instance_of >= scene.meshes.size())
    throw Error(Status::invalid_argument, "objects[" + std::to_string(object_index) + "].instance_of",
                "mesh index " + std::to_string(*object.instance_of) + " is out of range (the scene has " +
                    std::to_string(scene.meshes.size()) + " shared meshes)");
  return {static_cast<std::uint32_t>(object_index), *object.instance_of, placement(scene, object_index),
          object.materials};
}

// The sizes of the flat arrays (objects with their own mesh) and whether any
// of those has uvs, checked against the memory cap.
struct FlatSizes {
  std::size_t vertices = 0, triangles = 0;
  bool uvs = false;
};

FlatSizes flat_sizes(const Scene& scene) {
  FlatSizes n;
  for (const Object& o : scene.objects) {
    if (o.instance_of) continue;
    n.vertices += o.mesh.positions.size();
    n.triangles += o.mesh.triangles.size();
    n.uvs = n.uvs || !o.mesh.uvs.empty();
  }
  check_memory(n.vertices, 2 * sizeof(glm::vec3), "objects", "world-space vertices");
  check_memory(n.triangles, sizeof(glm::uvec3) + sizeof(glm::vec3) + 3 * sizeof(std::uint32_t), "objects",
               "world-space triangles");
  if (n.uvs) check_memory(n.triangles, 3 * sizeof(glm::vec2), "objects", "texture coordinates");
  return n;
}

// Object i's kept triangles into the flat arrays, its vertices starting at
// `first`.
void append_object_triangles(SceneGeometry& g, const Object& object, std::size_t i, std::size_t first, bool uvs,
                             const Progress* progress) {
  const Mesh& mesh = object.mesh;
  g.degenerate_triangles += for_each_kept_triangle(mesh, progress, [&](std::size_t t) {
    const std::uint32_t slot = mesh.material_indices.empty() ? 0u : mesh.material_indices[t];
    g.triangles.push_back(mesh.triangles[t] + glm::uvec3(static_cast<std::uint32_t>(first)));
    g.triangle_material.push_back(object.materials.at(slot));
    g.triangle_object.push_back(static_cast<std::uint32_t>(i));
    g.triangle_source.push_back(static_cast<std::uint32_t>(t));
    if (uvs)
      for (std::size_t k = 0; k < 3; ++k)
        g.corner_uvs.push_back(mesh.uvs.empty() ? glm::vec2(0.0f) : mesh.uvs[3 * t + k]);
  });
}

// Reserves `n` elements of `v`, whose whole 2 MiB pages are advised onto
// transparent huge pages before anything is written to them. Faulting in
// these arrays, one 4 KiB page at a time, was 36 % of the page faults of a
// 1M-triangle ray-traced `illum render` (perf -e page-faults, 12,000 of
// 33,000, each several microseconds on this kind of VM); a 2 MiB page
// faults once. A hint the kernel may decline (as the scene reader's
// buffers are advised).
template <class V>
void reserve_on_huge_pages(V& v, std::size_t n) {
  constexpr std::uintptr_t huge = std::uintptr_t{2} << 20;
  v.reserve(n);
  const auto at = reinterpret_cast<std::uintptr_t>(v.data());
  const std::uintptr_t begin = (at + huge - 1) & ~(huge - 1), end = (at + n * sizeof(*v.data())) & ~(huge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

void reserve_flat(SceneGeometry& g, const FlatSizes& n, std::size_t objects) {
  reserve_on_huge_pages(g.positions, n.vertices);
  g.positions.resize(n.vertices);
  reserve_on_huge_pages(g.normals, n.vertices);
  g.normals.resize(n.vertices);
  reserve_on_huge_pages(g.triangles, n.triangles);
  reserve_on_huge_pages(g.triangle_material, n.triangles);
  reserve_on_huge_pages(g.triangle_object, n.triangles);
  reserve_on_huge_pages(g.triangle_source, n.triangles);
  reserve_on_huge_pages(g.face_normals, n.triangles);
  g.object_first_vertex.reserve(objects + 1);
  if (n.uvs) reserve_on_huge_pages(g.corner_uvs, 3 * n.triangles);
}

// Every object with its own mesh into the flat arrays; every instance into
// `instances`.
std::vector<Placement> place_objects(SceneGeometry& g, const Scene& scene, const FlatSizes& n,
                                     NormalWeighting weighting, Progress* progress) {
  std::vector<Placement> by_object(scene.objects.size());
  std::size_t first = 0;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (progress) {
      progress->check_cancelled();
      progress->report(static_cast<double>(i) / static_cast<double>(scene.objects.size()));
    }
    const Object& object = scene.objects[i];
    g.object_first_vertex.push_back(static_cast<std::uint32_t>(first));
    if (object.instance_of) {
      g.instances.push_back(build_instance(scene, i));
      by_object[i] = placement(g.instances.back());
      continue;
    }
    by_object[i] = placement(scene, i);
    std::vector<glm::vec3> computed;
    place_vertices(g, first, object.mesh.positions, object_normals(object.mesh, weighting, progress, computed),
                   by_object[i], progress);
    append_object_triangles(g, object, i, first, n.uvs, progress);
    first += object.mesh.positions.size();
  }
  g.object_first_vertex.push_back(static_cast<std::uint32_t>(first));
  return by_object;
}

// Placements of the flat arrays' objects (instances' entries unused).
std::vector<Placement> flat_placements(const Scene& scene) {
  std::vector<Placement> by_object(scene.objects.size());
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    if (!scene.objects[i].instance_of) by_object[i] = placement(scene, i);
  return by_object;
}

}  // namespace

glm::vec3 ObjectPlacement::normal(const glm::vec3& object_normal) const {
  const glm::vec3 n = normal_matrix * object_normal;
  if (rescaled) return rescale * n;
  const float len = glm::length(n);
  return len > 0.0f ? n / len : glm::vec3(0.0f, 0.0f, 1.0f);
}

glm::vec3 ObjectPlacement::face_normal(const std::array<glm::vec3, 3>& p, const glm::vec3& first_normal) const {
  glm::vec3 n = triangle_normal(p[0], p[1], p[2]);
  if (mirrored) n = -n;
  return n == glm::vec3(0.0f) ? first_normal : n;
}

std::uint64_t next_geometry_generation() {
  static std::atomic<std::uint64_t> last{0};
  return last.fetch_add(1, std::memory_order_relaxed) + 1;
}

SceneGeometry build_scene_geometry(const Scene& scene, NormalWeighting weighting, Progress* progress) {
  SceneGeometry g;
  g.generation = next_geometry_generation();
  const FlatSizes n = flat_sizes(scene);
  reserve_flat(g, n, scene.objects.size());
  g.meshes.reserve(scene.meshes.size());
  for (const SharedMesh& shared : scene.meshes) g.meshes.push_back(build_mesh_geometry(shared.mesh, weighting, progress));
  const std::vector<Placement> by_object = place_objects(g, scene, n, weighting, progress);
  for (const InstanceGeometry& i : g.instances) g.degenerate_triangles += g.meshes[i.mesh].degenerate_triangles;
  if (progress) progress->check_cancelled();
  g.face_normals.resize(g.triangles.size());
  compute_face_normals(g, by_object);
  update_bounds(g);
  return g;
}

void update_object_transform(SceneGeometry& g, const Scene& scene, std::size_t object_index) {
  g.generation = next_geometry_generation();
  g.flat_cache = std::make_shared<SceneGeometry::FlatCache>();
  const Object& object = scene.objects[object_index];
  if (object.instance_of) {
    for (InstanceGeometry& i : g.instances)
      if (i.object == object_index) i = build_instance(scene, object_index);
  } else {
    std::vector<glm::vec3> computed;
    place_vertices(g, g.object_first_vertex[object_index], object.mesh.positions,
                   object_normals(object.mesh, scene.render.normal_weighting, nullptr, computed),
                   placement(scene, object_index), nullptr);
  }
  compute_face_normals(g, flat_placements(scene));
  update_bounds(g);
}

WorldTriangle SceneGeometry::world_triangle(std::uint32_t instance, std::uint32_t triangle) const {
  WorldTriangle w;
  if (instance == kNoInstance) {
    const glm::uvec3 t = triangles[triangle];
    w.positions = {positions[t.x], positions[t.y], positions[t.z]};
    // A stripped copy may have no vertex normals (has_vertex_normals): then
    // they stay zero and the face normal stands for them.
    const glm::vec3 zero(0.0f);
    w.normals = has_vertex_normals(kNoInstance) ? std::array<glm::vec3, 3>{normals[t.x], normals[t.y], normals[t.z]}
                                                : std::array<glm::vec3, 3>{zero, zero, zero};
    w.face_normal = face_normals[triangle];
    w.material = triangle_material[triangle];
    w.object = triangle_object[triangle];
    w.source = triangle_source[triangle];
    return w;
  }
  const InstanceGeometry& i = instances[instance];
  const MeshGeometry& m = meshes[i.mesh];
  const Placement& place = placement(i);
  const glm::uvec3 t = m.triangles[triangle];
  for (int k = 0; k < 3; ++k) {
    w.positions[k] = place.position(m.positions[t[k]]);
    w.normals[k] = place.normal(m.normals[t[k]]);
  }
  w.face_normal = place.face_normal(w.positions, w.normals[0]);
  w.material = i.materials[m.triangle_slot[triangle]];
  w.object = i.object;
  w.source = m.triangle_source[triangle];
  return w;
}

std::array<glm::vec2, 3> SceneGeometry::triangle_uvs(std::uint32_t instance, std::uint32_t triangle) const {
  std::array<glm::vec2, 3> uv{glm::vec2(0.0f), glm::vec2(0.0f), glm::vec2(0.0f)};
  const std::vector<glm::vec2>& source = instance == kNoInstance ? corner_uvs : meshes[instances[instance].mesh].corner_uvs;
  if (source.empty()) return uv;
  for (std::size_t k = 0; k < 3; ++k) uv[k] = source[3 * static_cast<std::size_t>(triangle) + k];
  return uv;
}

namespace {

// The flattened copy: the flat arrays' objects as they are, each instance's
// triangles placed where its object's vertices go, in object order.
SceneGeometry flatten(const SceneGeometry& g) {
  SceneGeometry f;
  // The same geometry: the same key for renderers' caches, counts and bounds.
  std::tie(f.generation, f.degenerate_triangles, f.bounds_min, f.bounds_max) =
      std::tie(g.generation, g.degenerate_triangles, g.bounds_min, g.bounds_max);
  const std::size_t objects = g.object_first_vertex.empty() ? 0 : g.object_first_vertex.size() - 1;
  std::vector<std::uint32_t> instance_of_object(objects, SceneGeometry::kNoInstance);
  for (std::size_t i = 0; i < g.instances.size(); ++i) instance_of_object[g.instances[i].object] = static_cast<std::uint32_t>(i);
  const bool uvs = !g.corner_uvs.empty() ||
                   std::any_of(g.meshes.begin(), g.meshes.end(), [](const MeshGeometry& m) { return !m.corner_uvs.empty(); });
  std::size_t flat_triangle = 0;
  for (std::size_t o = 0; o < objects; ++o) {
    const std::uint32_t first = static_cast<std::uint32_t>(f.positions.size());
    f.object_first_vertex.push_back(first);
    const std::uint32_t inst = instance_of_object[o];
    if (inst == SceneGeometry::kNoInstance) {
      f.positions.insert(f.positions.end(), g.positions.begin() + g.object_first_vertex[o],
                         g.positions.begin() + g.object_first_vertex[o + 1]);
      f.normals.insert(f.normals.end(), g.normals.begin() + g.object_first_vertex[o],
                       g.normals.begin() + g.object_first_vertex[o + 1]);
      for (; flat_triangle < g.triangles.size() && g.triangle_object[flat_triangle] == o; ++flat_triangle) {
        const glm::uvec3 shift(first - g.object_first_vertex[o]);
        f.triangles.push_back(g.triangles[flat_triangle] + shift);
        f.face_normals.push_back(g.face_normals[flat_triangle]);
        f.triangle_material.push_back(g.triangle_material[flat_triangle]);
        f.triangle_object.push_back(static_cast<std::uint32_t>(o));
        f.triangle_source.push_back(g.triangle_source[flat_triangle]);
        const auto uv = g.triangle_uvs(SceneGeometry::kNoInstance, static_cast<std::uint32_t>(flat_triangle));
        if (uvs) f.corner_uvs.insert(f.corner_uvs.end(), uv.begin(), uv.end());
      }
      continue;
    }
    const InstanceGeometry& i = g.instances[inst];
    const MeshGeometry& m = g.meshes[i.mesh];
    const Placement& place = placement(i);
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
      f.positions.push_back(place.position(m.positions[v]));
      f.normals.push_back(place.normal(m.normals[v]));
    }
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      const WorldTriangle w = g.world_triangle(inst, static_cast<std::uint32_t>(t));
      f.triangles.push_back(m.triangles[t] + glm::uvec3(first));
      f.face_normals.push_back(w.face_normal);
      f.triangle_material.push_back(w.material);
      f.triangle_object.push_back(static_cast<std::uint32_t>(o));
      f.triangle_source.push_back(w.source);
      const auto uv = g.triangle_uvs(inst, static_cast<std::uint32_t>(t));
      if (uvs) f.corner_uvs.insert(f.corner_uvs.end(), uv.begin(), uv.end());
    }
  }
  f.object_first_vertex.push_back(static_cast<std::uint32_t>(f.positions.size()));
  return f;
}

}  // namespace

const SceneGeometry& SceneGeometry::flattened() const {
  if (instances.empty()) return *this;
  std::lock_guard lock(flat_cache->mutex);
  if (!flat_cache->flat) flat_cache->flat = std::make_unique<const SceneGeometry>(flatten(*this));
  return *flat_cache->flat;
}

}  // namespace illum
