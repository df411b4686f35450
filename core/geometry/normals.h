#pragma once
// Surface normals, as the seed defines them ("Surface Normals"; "Vertex Normal
// Vectors").
#include <vector>

#include <glm/glm.hpp>

#include "core/scene/scene.h"
#include "core/util/parallel.h"

namespace illum {

// N = (v2 - v1) x (v3 - v1) / |(v2 - v1) x (v3 - v1)|; the zero vector for a
// degenerate (zero-area or non-finite) triangle, never a NaN.
glm::vec3 triangle_normal(const glm::vec3& v1, const glm::vec3& v2, const glm::vec3& v3);
bool is_degenerate(const glm::vec3& v1, const glm::vec3& v2, const glm::vec3& v3);

// Per-vertex unit normals: the normalized weighted average of the unit normals
// of the triangles sharing each vertex. `equal` weights every triangle alike
// (the seed's default), `area` by triangle area, `angle` by the corner angle at
// the vertex. Degenerate triangles do not contribute; a vertex used by none
// gets (0,0,1). `progress`, when given, is polled for cancellation.
std::vector<glm::vec3> compute_vertex_normals(const std::vector<glm::vec3>& positions,
                                              const std::vector<glm::uvec3>& triangles,
                                              NormalWeighting weighting, const Progress* progress = nullptr);

// The matrix that carries normals from object to world space: the inverse
// transpose of the upper 3x3 of world_from_object (A^-T n preserves n.(p-q)).
glm::mat3 normal_matrix(const glm::mat4& world_from_object);

}  // namespace illum
