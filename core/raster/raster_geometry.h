#pragma once
// The geometry as the z-buffer method draws it (issue 15, instancing):
// SceneGeometry::flattened()'s vertices and triangles, in its order and with
// its indices, read from the geometry as it is instead of from the copy.
// An instance's vertices are transformed from its shared object-space mesh
// when they are needed (ObjectPlacement, the same function the flattening
// uses, so every value is the flattened one bit for bit); memory for N
// instances is one mesh plus N placements.
//
// The flattened order is the objects' order, so a triangle's index here is
// its index in flattened() (the visibility buffer holds those indices):
// the image, the depth-tie order and every kept cache are the ones the copy
// would give. Without instances there is one part and the indices are the
// geometry's own.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/geometry/scene_geometry.h"

namespace illum {

class RasterGeometry {
 public:
  // A run of the flattened order drawn from one source: consecutive objects
  // of the flat arrays, or one instance.
  struct Part {
    std::uint32_t instance = SceneGeometry::kNoInstance;  // the flat arrays, or instances[instance]
    std::uint32_t first_vertex = 0, end_vertex = 0;        // flattened vertex indices [first, end)
    std::uint32_t first_triangle = 0, end_triangle = 0;    // flattened triangle indices [first, end)
    std::uint32_t source_triangle = 0;                     // flat arrays: index of the first in geometry.triangles
    // The part's triangle k is triangles[k] + vertex_shift (flattened vertex
    // indices; unsigned wrap-around subtracts for the flat arrays).
    const glm::uvec3* triangles = nullptr;
    std::uint32_t vertex_shift = 0;
    // The part's vertex k: positions[k], world space when placement is null,
    // else object space, placed by *placement; normals likewise.
    const glm::vec3* positions = nullptr;
    const glm::vec3* normals = nullptr;
    const ObjectPlacement* placement = nullptr;
  };

  // A triangle of the flattened order in world space (its WorldTriangle)
  // with its flattened corner indices and where it comes from.
  struct Triangle {
    WorldTriangle world;
    glm::uvec3 corners{0u};        // flattened vertex indices
    std::uint32_t instance = 0;    // SceneGeometry::kNoInstance or an instance
    std::uint32_t source = 0;      // index into geometry.triangles or the instance's mesh triangles
  };

  explicit RasterGeometry(const SceneGeometry& geometry);

  const SceneGeometry& scene() const { return *geometry_; }
  std::size_t vertex_count() const { return vertex_count_; }
  std::size_t triangle_count() const { return triangle_count_; }
  const std::vector<Part>& parts() const { return parts_; }
  // The part holding flattened triangle `t` / vertex `v` (binary search).
  // Inline for the one part of a scene without instances (once per run of
  // samples in the Gouraud shader).
  const Part& part_of_triangle(std::uint32_t t) const {
    return parts_.size() == 1 ? parts_.front() : search_triangle_part(t);
  }
  const Part& part_of_vertex(std::uint32_t v) const {
    return parts_.size() == 1 ? parts_.front() : search_vertex_part(v);
  }

  static glm::uvec3 corners(const Part& p, std::uint32_t t) {
    return p.triangles[t - p.first_triangle] + glm::uvec3(p.vertex_shift);
  }
  static glm::vec3 position(const Part& p, std::uint32_t v) {
    const glm::vec3& q = p.positions[v - p.first_vertex];
    return p.placement ? p.placement->position(q) : q;
  }
  static glm::vec3 normal(const Part& p, std::uint32_t v) {
    const glm::vec3& n = p.normals[v - p.first_vertex];
    return p.placement ? p.placement->normal(n) : n;
  }
  // Where flattened triangle t of part p comes from: (instance, triangle)
  // as SceneGeometry's accessors take them.
  static std::uint32_t source(const Part& p, std::uint32_t t) { return p.source_triangle + (t - p.first_triangle); }
  Triangle triangle(const Part& p, std::uint32_t t) const;
  Triangle triangle(std::uint32_t t) const { return triangle(part_of_triangle(t), t); }

  // Walks the parts forwards for indices that never decrease (a tile's
  // triangles, a chunk's vertices): amortized O(1) per index.
  class Cursor {
   public:
    explicit Cursor(const RasterGeometry& g) : part_(g.parts_.data()) {}
    // From the part holding the first index to come (part_of_*).
    explicit Cursor(const Part& from) : part_(&from) {}
    const Part& triangle_part(std::uint32_t t) {
      while (t >= part_->end_triangle) ++part_;
      return *part_;
    }
    const Part& vertex_part(std::uint32_t v) {
      while (v >= part_->end_vertex) ++part_;
      return *part_;
    }

   private:
    const Part* part_;
  };

 private:
  void add_flat(std::uint32_t first_vertex, std::uint32_t end_vertex, std::uint32_t first_triangle,
                std::uint32_t end_triangle);
  void add_instance(std::uint32_t instance);
  const Part& search_triangle_part(std::uint32_t t) const;
  const Part& search_vertex_part(std::uint32_t v) const;

  const SceneGeometry* geometry_;
  std::vector<Part> parts_;
  std::uint32_t vertex_count_ = 0, triangle_count_ = 0;
};

}  // namespace illum
