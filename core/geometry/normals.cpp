#include "core/geometry/normals.h"

#include <algorithm>
#include <cmath>

namespace illum {
namespace {

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

glm::vec3 triangle_normal(const glm::vec3& v1, const glm::vec3& v2, const glm::vec3& v3) {
  const glm::vec3 c = glm::cross(v2 - v1, v3 - v1);
  const float len = glm::length(c);
  if (!(len > 0.0f) || !std::isfinite(len)) return glm::vec3(0.0f);
  return c / len;
}

bool is_degenerate(const glm::vec3& v1, const glm::vec3& v2, const glm::vec3& v3) {
  if (!finite(v1) || !finite(v2) || !finite(v3)) return true;
  return triangle_normal(v1, v2, v3) == glm::vec3(0.0f);
}

std::vector<glm::vec3> compute_vertex_normals(const std::vector<glm::vec3>& positions,
                                              const std::vector<glm::uvec3>& triangles,
                                              NormalWeighting weighting, const Progress* progress) {
  // Accumulated in double so the result does not depend on float rounding of
  // long sums around high-valence vertices.
  std::vector<glm::dvec3> sum(positions.size(), glm::dvec3(0.0));
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    if (progress && (i & 0xffff) == 0) progress->check_cancelled();
    const glm::uvec3& t = triangles[i];
    const glm::vec3 &a = positions[t.x], &b = positions[t.y], &c = positions[t.z];
    const glm::vec3 n = triangle_normal(a, b, c);
    if (n == glm::vec3(0.0f)) continue;
    const glm::dvec3 dn(n);
    switch (weighting) {
      case NormalWeighting::equal:
        sum[t.x] += dn;
        sum[t.y] += dn;
        sum[t.z] += dn;
        break;
      case NormalWeighting::area: {
        const double area = 0.5 * glm::length(glm::cross(glm::dvec3(b - a), glm::dvec3(c - a)));
        sum[t.x] += area * dn;
        sum[t.y] += area * dn;
        sum[t.z] += area * dn;
        break;
      }
      case NormalWeighting::angle: {
        auto corner = [](const glm::vec3& p, const glm::vec3& q, const glm::vec3& r) {
          const glm::dvec3 u = glm::normalize(glm::dvec3(q - p)), v = glm::normalize(glm::dvec3(r - p));
          return std::acos(std::clamp(glm::dot(u, v), -1.0, 1.0));
        };
        sum[t.x] += corner(a, b, c) * dn;
        sum[t.y] += corner(b, c, a) * dn;
        sum[t.z] += corner(c, a, b) * dn;
        break;
      }
    }
  }
  std::vector<glm::vec3> normals(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const double len = glm::length(sum[i]);
    normals[i] = len > 0.0 ? glm::vec3(sum[i] / len) : glm::vec3(0.0f, 0.0f, 1.0f);
  }
  return normals;
}

glm::mat3 normal_matrix(const glm::mat4& world_from_object) {
  return glm::transpose(glm::inverse(glm::mat3(world_from_object)));
}

}  // namespace illum
