// Step 1 of radiosity: patches from the input triangles (issue 5).
#include "core/radiosity/patch_mesh.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/radiosity/form_factor.h"
#include "core/util/error.h"

namespace illum {
namespace {

// A SceneGeometry by hand: positions, triangles, one material per triangle.
SceneGeometry geometry_of(std::vector<glm::vec3> positions, std::vector<glm::uvec3> triangles,
                          std::vector<std::uint32_t> materials = {}) {
  SceneGeometry g;
  g.positions = std::move(positions);
  g.triangles = std::move(triangles);
  for (const glm::uvec3& t : g.triangles) {
    g.face_normals.push_back(glm::normalize(glm::cross(g.positions[t.y] - g.positions[t.x], g.positions[t.z] - g.positions[t.x])));
    g.triangle_object.push_back(0);
    g.triangle_source.push_back(static_cast<std::uint32_t>(g.triangle_source.size()));
  }
  g.triangle_material = materials.empty() ? std::vector<std::uint32_t>(g.triangles.size(), 0) : materials;
  g.normals.assign(g.positions.size(), glm::vec3(0, 0, 1));
  g.object_first_vertex = {0, static_cast<std::uint32_t>(g.positions.size())};
  g.bounds_min = g.bounds_max = g.positions[0];
  for (const glm::vec3& p : g.positions) {
    g.bounds_min = glm::min(g.bounds_min, p);
    g.bounds_max = glm::max(g.bounds_max, p);
  }
  return g;
}

double root_area(const PatchRoot& r) {
  std::vector<glm::dvec3> p;
  for (int k = 0; k < r.sides; ++k) p.push_back(glm::dvec3(r.corners[k]));
  return polygon_area(p);
}

TEST(PatchMesh, CoplanarTrianglePairsBecomeQuadsCutToTheMaximumSize) {
  // A 4 x 2 rectangle as two triangles, max size 1: one quad root of 4 x 2
  // base patches that tile it.
  const SceneGeometry g = geometry_of({{0, 0, 0}, {4, 0, 0}, {4, 2, 0}, {0, 2, 0}}, {{0, 1, 2}, {0, 2, 3}});
  Progress progress;
  const PatchMesh m = build_patch_mesh(g, 1.0f, progress);
  ASSERT_EQ(m.roots.size(), 1u);
  EXPECT_EQ(m.quad_roots, 1u);
  const PatchRoot& r = m.roots[0];
  EXPECT_TRUE(r.is_quad());
  EXPECT_EQ(r.nu * r.nv, 8);
  EXPECT_EQ(m.triangle_root[0], 0u);
  EXPECT_EQ(m.triangle_root[1], 0u);
  ASSERT_EQ(m.base_patches.size(), 8u);
  double area = 0.0;
  for (const Cell& c : m.base_patches) {
    std::array<glm::dvec3, 4> p;
    const int n = cell_polygon(r, c, p);
    ASSERT_EQ(n, 4);
    const double a = polygon_area(std::span<const glm::dvec3>(p.data(), n));
    EXPECT_NEAR(a, 1.0, 1e-9);
    for (int k = 0; k < 4; ++k) EXPECT_LE(glm::length(p[(k + 1) % 4] - p[k]), 1.0 + 1e-9);
    area += a;
    EXPECT_NEAR(glm::dot(polygon_normal(std::span<const glm::dvec3>(p.data(), n)), glm::dvec3(0, 0, 1)), 1.0, 1e-12);
  }
  EXPECT_NEAR(area, 8.0, 1e-9);
}

TEST(PatchMesh, FoldedOrMixedPairsStayTriangles) {
  // Folded along the diagonal: not coplanar.
  const SceneGeometry folded = geometry_of({{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5f}, {0, 1, 0}}, {{0, 1, 3}, {1, 2, 3}});
  Progress progress;
  EXPECT_EQ(build_patch_mesh(folded, 1.0f, progress).triangle_roots, 2u);
  // Coplanar but of two materials.
  const SceneGeometry mixed = geometry_of({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}}, {0, 1});
  EXPECT_EQ(build_patch_mesh(mixed, 1.0f, progress).triangle_roots, 2u);
}

TEST(PatchMesh, TrianglesAreSplitUntilSmallEnough) {
  // Longest edge 5: with max size 1, three 4-splits (5/8 <= 1 < 5/4).
  const SceneGeometry g = geometry_of({{0, 0, 0}, {4, 0, 0}, {0, 3, 0}}, {{0, 1, 2}});
  Progress progress;
  const PatchMesh m = build_patch_mesh(g, 1.0f, progress);
  ASSERT_EQ(m.roots.size(), 1u);
  EXPECT_EQ(m.roots[0].nu, 3);
  ASSERT_EQ(m.base_patches.size(), 64u);
  double area = 0.0;
  for (const Cell& c : m.base_patches) {
    std::array<glm::dvec3, 4> p;
    const int n = cell_polygon(m.roots[0], c, p);
    ASSERT_EQ(n, 3);
    area += polygon_area(std::span<const glm::dvec3>(p.data(), n));
    // Every base patch faces the way the root does (up and down cells alike).
    EXPECT_GT(polygon_normal(std::span<const glm::dvec3>(p.data(), n)).z, 0.999);
  }
  EXPECT_NEAR(area, root_area(m.roots[0]), 1e-9);
}

TEST(PatchMesh, CellParentsUndoCellChildren) {
  for (bool triangle : {false, true})
    for (bool down : {false, true}) {
      if (!triangle && down) continue;
      const Cell c{3, 2, down, 4 * (kLatticeSize >> 2), 2 * (kLatticeSize >> 2)};
      for (const Cell& child : cell_children(c, triangle)) {
        EXPECT_EQ(child.level, 3);
        EXPECT_EQ(cell_parent(child, triangle), c);
        EXPECT_TRUE(cell_contains(c, child, triangle));
      }
    }
}

TEST(PatchMesh, LatticeCoordinatesInvertTheRootMap) {
  // The Cornell box floor (a non-rectangular quad) and a triangle.
  const SceneGeometry g = geometry_of({{552.8f, 0, 0}, {0, 0, 0}, {0, 0, 559.2f}, {549.6f, 0, 559.2f}, {0, 5, 0}, {3, 5, 1}, {1, 5, 4}},
                                      {{0, 1, 2}, {0, 2, 3}, {4, 6, 5}}, {0, 0, 1});
  Progress progress;
  const PatchMesh m = build_patch_mesh(g, 100.0f, progress);
  ASSERT_EQ(m.roots.size(), 2u);
  for (const PatchRoot& r : m.roots) {
    const double su = r.is_quad() ? r.nu * double(kLatticeSize) : kLatticeSize;
    const double sv = r.is_quad() ? r.nv * double(kLatticeSize) : kLatticeSize;
    for (double a : {0.1, 0.5, 0.8})
      for (double b : {0.05, 0.3, 0.15}) {
        if (!r.is_quad() && a + b > 1.0) continue;  // outside the triangle
        const glm::dvec3 p = root_point(r, a * su, b * sv);
        const glm::dvec2 q = root_lattice_coordinates(r, p);
        EXPECT_NEAR(q.x / su, a, 1e-6);
        EXPECT_NEAR(q.y / sv, b, 1e-6);
      }
  }
}

TEST(PatchMesh, RejectsABadPatchSize) {
  const SceneGeometry g = geometry_of({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
  Progress progress;
  try {
    build_patch_mesh(g, -1.0f, progress);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("render.radiosity.max_patch_size"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace illum
