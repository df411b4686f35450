#pragma once
// World-space triangle soup built from a Scene: the structure every renderer
// consumes (the rasterizer, the Embree scene, radiosity meshing). Built once per
// geometry change; material edits do not invalidate it.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/scene/scene.h"
#include "core/util/parallel.h"

namespace illum {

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
