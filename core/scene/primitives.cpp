#include "core/scene/primitives.h"

#include <cmath>

namespace illum {

Mesh make_uv_sphere(int segments, int rings, float radius) {
  Mesh mesh;
  const float pi = 3.14159265358979323846f;
  // Poles are single vertices; rings-1 latitude circles between them.
  mesh.positions.push_back({0.0f, 0.0f, radius});
  mesh.normals.push_back({0.0f, 0.0f, 1.0f});
  for (int r = 1; r < rings; ++r) {
    const float theta = pi * static_cast<float>(r) / static_cast<float>(rings);
    for (int s = 0; s < segments; ++s) {
      const float phi = 2.0f * pi * static_cast<float>(s) / static_cast<float>(segments);
      const glm::vec3 n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      mesh.positions.push_back(radius * n);
      mesh.normals.push_back(n);
    }
  }
  mesh.positions.push_back({0.0f, 0.0f, -radius});
  mesh.normals.push_back({0.0f, 0.0f, -1.0f});
  const auto ring_vertex = [&](int r, int s) {
    return static_cast<unsigned>(1 + (r - 1) * segments + (s % segments));
  };
  const unsigned south = static_cast<unsigned>(mesh.positions.size() - 1);
  for (int s = 0; s < segments; ++s) mesh.triangles.push_back({0u, ring_vertex(1, s), ring_vertex(1, s + 1)});
  for (int r = 1; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const unsigned a = ring_vertex(r, s), b = ring_vertex(r + 1, s), c = ring_vertex(r + 1, s + 1),
                     d = ring_vertex(r, s + 1);
      mesh.triangles.push_back({a, b, c});
      mesh.triangles.push_back({a, c, d});
    }
  }
  for (int s = 0; s < segments; ++s)
    mesh.triangles.push_back({ring_vertex(rings - 1, s), south, ring_vertex(rings - 1, s + 1)});
  return mesh;
}

Mesh make_grid(int nx, int ny, float sx, float sy) {
  Mesh mesh;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      mesh.positions.push_back({sx * (static_cast<float>(i) / static_cast<float>(nx) - 0.5f),
                                sy * (static_cast<float>(j) / static_cast<float>(ny) - 0.5f), 0.0f});
      mesh.normals.push_back({0.0f, 0.0f, 1.0f});
    }
  const auto v = [&](int i, int j) { return static_cast<unsigned>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      mesh.triangles.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
      mesh.triangles.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
    }
  return mesh;
}

Mesh make_box(float h) {
  Mesh mesh;
  // One quad per face, vertices not shared between faces so normals stay flat.
  const glm::vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const glm::vec3& n : axes) {
    const glm::vec3 u = std::abs(n.z) > 0.5f ? glm::vec3(1, 0, 0) : glm::vec3(0, 0, 1);
    const glm::vec3 t = glm::cross(n, u);
    const glm::vec3 b = glm::cross(n, t);
    const unsigned base = static_cast<unsigned>(mesh.positions.size());
    const glm::vec3 corners[4] = {n - t - b, n + t - b, n + t + b, n - t + b};
    for (const glm::vec3& c : corners) {
      mesh.positions.push_back(h * c);
      mesh.normals.push_back(n);
    }
    // (t, b, n) is right-handed, so corners run counter-clockwise seen from outside.
    mesh.triangles.push_back({base, base + 1, base + 2});
    mesh.triangles.push_back({base, base + 2, base + 3});
  }
  return mesh;
}

Mesh make_torus(int segments, int sides, float major_radius, float minor_radius) {
  Mesh mesh;
  const float pi = 3.14159265358979323846f;
  for (int i = 0; i < segments; ++i) {
    const float u = 2.0f * pi * static_cast<float>(i) / static_cast<float>(segments);
    const glm::vec3 centre(major_radius * std::cos(u), major_radius * std::sin(u), 0.0f);
    const glm::vec3 radial(std::cos(u), std::sin(u), 0.0f);
    for (int j = 0; j < sides; ++j) {
      const float v = 2.0f * pi * static_cast<float>(j) / static_cast<float>(sides);
      const glm::vec3 n = std::cos(v) * radial + std::sin(v) * glm::vec3(0.0f, 0.0f, 1.0f);
      mesh.positions.push_back(centre + minor_radius * n);
      mesh.normals.push_back(n);
    }
  }
  const auto idx = [&](int i, int j) { return static_cast<unsigned>((i % segments) * sides + (j % sides)); };
  for (int i = 0; i < segments; ++i)
    for (int j = 0; j < sides; ++j) {
      const unsigned a = idx(i, j), b = idx(i + 1, j), c = idx(i + 1, j + 1), d = idx(i, j + 1);
      mesh.triangles.push_back({a, b, c});
      mesh.triangles.push_back({a, c, d});
    }
  return mesh;
}

}  // namespace illum
