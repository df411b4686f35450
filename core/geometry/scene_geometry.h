#pragma once
// World-space triangle soup built from a Scene: the structure every renderer
// consumes (the rasterizer, the Embree scene, radiosity meshing). Built once per
// geometry change; material edits do not invalidate it.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include <glm/glm.hpp>

#include "core/scene/scene.h"
#include "core/util/parallel.h"

namespace illum {

// A shared mesh (Scene::meshes, extension) in its own object space, built
// once for all its instances: what flattening would compute per instance
// before the transform (vertex normals computed when the mesh has none).
struct MeshGeometry {
  std::vector<glm::vec3> positions;              // object space
  std::vector<glm::vec3> normals;                // object space, per vertex
  std::vector<glm::uvec3> triangles;             // degenerate ones left out
  std::vector<std::uint32_t> triangle_slot;      // material slot, into an instance's Object::materials
  std::vector<std::uint32_t> triangle_source;    // index of the triangle in the mesh
  std::vector<glm::vec2> corner_uvs;             // 3 per kept triangle; empty when the mesh has none
  std::size_t degenerate_triangles = 0;
};

// How one object's vertices go to world space: the one place both the
// flattened arrays and the instances take their world values from, so the
// two agree bit for bit.
struct ObjectPlacement {
  glm::mat4 world_from_object{1.0f};
  glm::mat3 normal_matrix{1.0f};  // A^-T, see normal_matrix()
  float rescale = 1.0f;           // GL_RESCALE_NORMAL's factor, or 1 (normals renormalized)
  bool rescaled = false;          // true: normals are rescale * A^-T n, not renormalized
  bool mirrored = false;          // negative determinant: face normals flip

  glm::vec3 position(const glm::vec3& p) const { return glm::vec3(world_from_object * glm::vec4(p, 1.0f)); }
  // A^-T n, renormalized: the seed's "Vertex Normal Vectors" (or rescaled).
  glm::vec3 normal(const glm::vec3& object_normal) const;
  // The cross product of the world edges, flipped when the transform
  // mirrors so it agrees with A^-T n; the first vertex normal for a
  // triangle degenerate after the transform only.
  glm::vec3 face_normal(const std::array<glm::vec3, 3>& world_positions, const glm::vec3& first_normal) const;
};

// One object that is an instance of a shared mesh: where it is and which
// materials it gives the mesh's slots.
struct InstanceGeometry {
  std::uint32_t object = 0;  // index into Scene::objects
  std::uint32_t mesh = 0;    // index into SceneGeometry::meshes (= Scene::meshes)
  ObjectPlacement placement;
  std::vector<std::uint32_t> materials;  // the object's: slot -> index into Scene::materials
};

// A triangle in world space as a renderer shades it: the same values the
// flattened geometry's arrays hold for it, bit for bit.
struct WorldTriangle {
  std::array<glm::vec3, 3> positions;
  std::array<glm::vec3, 3> normals;
  glm::vec3 face_normal;
  std::uint32_t material = 0;  // index into Scene::materials
  std::uint32_t object = 0;    // index into Scene::objects
  std::uint32_t source = 0;    // index of the triangle in its object's mesh
};

struct SceneGeometry {
  std::vector<glm::vec3> positions;  // world space, all objects' vertices concatenated
  std::vector<glm::vec3> normals;    // world space, unit, per vertex
  std::vector<glm::uvec3> triangles;          // into positions; degenerate ones left out
  std::vector<glm::vec3> face_normals;        // world space, unit, per triangle
  std::vector<std::uint32_t> triangle_material;  // index into Scene::materials
  std::vector<std::uint32_t> triangle_object;    // index into Scene::objects
  std::vector<std::uint32_t> triangle_source;    // index of the triangle in its object's mesh
  // Texture coordinates per corner, 3 per triangle in `triangles` order
  // (zero for a mesh without uvs); empty when no object has uvs. Carried
  // here so every renderer (and a renderer's stripped copy of the scene)
  // finds a triangle's uvs from the geometry alone.
  std::vector<glm::vec2> corner_uvs;
  std::vector<std::uint32_t> object_first_vertex;  // per object, + one past the end
  std::size_t degenerate_triangles = 0;  // skipped, reported as a warning
  glm::vec3 bounds_min{0.0f}, bounds_max{0.0f};
  // Unique in the process for every geometry built and every in-place edit
  // (update_object_transform gives a new one): the key of whatever a
  // renderer builds from the geometry (BVH, visibility, kept hits). Never an
  // address or a size, which a rebuilt geometry may share with the old one.
  std::uint64_t generation = 0;

  // Instancing (extension). Objects that are instances of a shared mesh are
  // kept here, not in the arrays above (their object_first_vertex entries
  // span no vertices): memory grows with the shared meshes, not with the
  // triangles in the picture. A renderer that draws instances itself (the
  // ray tracer, through Embree instances) reads these; the others take
  // flattened().
  std::vector<MeshGeometry> meshes;
  std::vector<InstanceGeometry> instances;

  bool has_instances() const { return !instances.empty(); }
  static constexpr std::uint32_t kNoInstance = 0xffffffffu;
  // Triangle `triangle` of instances[instance] (or of the arrays above for
  // kNoInstance) in world space (normals zero where has_vertex_normals is
  // false). For an instance this transforms the triangle: a renderer
  // computes it once per hit and reads everything from it.
  WorldTriangle world_triangle(std::uint32_t instance, std::uint32_t triangle) const;
  // Parts of it (the flat arrays' values read directly, an instance's
  // computed as world_triangle does).
  std::uint32_t triangle_material_of(std::uint32_t instance, std::uint32_t triangle) const {
    if (instance == kNoInstance) return triangle_material[triangle];
    const InstanceGeometry& i = instances[instance];
    return i.materials[meshes[i.mesh].triangle_slot[triangle]];
  }
  std::uint32_t triangle_object_of(std::uint32_t instance, std::uint32_t triangle) const {
    return instance == kNoInstance ? triangle_object[triangle] : instances[instance].object;
  }
  std::array<glm::vec3, 3> triangle_positions(std::uint32_t instance, std::uint32_t triangle) const {
    if (instance != kNoInstance) return world_triangle(instance, triangle).positions;
    const glm::uvec3 t = triangles[triangle];
    return {positions[t.x], positions[t.y], positions[t.z]};
  }
  std::array<glm::vec3, 3> triangle_normals(std::uint32_t instance, std::uint32_t triangle) const {
    if (instance != kNoInstance) return world_triangle(instance, triangle).normals;
    const glm::uvec3 t = triangles[triangle];
    return {normals[t.x], normals[t.y], normals[t.z]};
  }
  glm::vec3 face_normal_of(std::uint32_t instance, std::uint32_t triangle) const {
    return instance == kNoInstance ? face_normals[triangle] : world_triangle(instance, triangle).face_normal;
  }
  // Whether vertex normals exist (the flat arrays' always do once built;
  // an instance's mesh always has them).
  bool has_vertex_normals(std::uint32_t instance) const {
    return instance != kNoInstance || normals.size() == positions.size();
  }
  // Per-corner uvs of a triangle (zero when its mesh has none).
  std::array<glm::vec2, 3> triangle_uvs(std::uint32_t instance, std::uint32_t triangle) const;

  // The same geometry with every instance copied out into the arrays above,
  // in object order: exactly what build_scene_geometry gives for the scene
  // with each instance written as its own copy of the mesh. *this when there
  // are no instances. Built on first use, kept (thread-safe), same
  // generation.
  const SceneGeometry& flattened() const;

  // Implementation detail: the kept flattened copy.
  struct FlatCache;
  std::shared_ptr<FlatCache> flat_cache = std::make_shared<FlatCache>();
};

struct SceneGeometry::FlatCache {
  std::mutex mutex;
  std::unique_ptr<const SceneGeometry> flat;
};

// A generation no geometry had before (process-wide, thread-safe, never 0).
std::uint64_t next_geometry_generation();

// True when vertex normals depend on the camera: the OpenGL model with
// GL_RESCALE_NORMAL emulation (the factor comes from the modelview matrix).
inline bool geometry_depends_on_camera(const RenderSettings& r) {
  return r.model == Model::opengl && r.opengl_normals == NormalRescale::rescale;
}

// Transforms every object to world space: positions by world_from_object,
// normals (given, or computed with `weighting`) by its inverse transpose and
// renormalized (or rescaled, see NormalRescale). Throws Error for a singular
// transform.
SceneGeometry build_scene_geometry(const Scene& scene, NormalWeighting weighting,
                                   Progress* progress = nullptr);

// Re-transforms one object after its transform changed (same topology).
void update_object_transform(SceneGeometry& geometry, const Scene& scene, std::size_t object_index);

}  // namespace illum
