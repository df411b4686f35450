#pragma once
// Step 1 of the seed's radiosity: mesh the scene into flat patches.
//
// Input triangles become *roots*: a pair of coplanar triangles sharing an edge
// and a material, forming a convex quadrilateral, becomes a quad root (the
// seed's quadrilateral patches); every other triangle a triangle root. A
// root is cut into *base patches* no larger than max_patch_size: a quad into
// an nu x nv grid of cells, a triangle by repeated 4-splits (edge midpoints).
// Base patches are refined further, adaptively, by 4-splits (issue 5: small
// where light changes quickly), so every element of the hierarchy is a *cell*
// of one root, addressed by integer lattice coordinates.
#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/geometry/scene_geometry.h"
#include "core/util/parallel.h"

namespace illum {

// Lattice units per base-patch side (quads) or per root side (triangles):
// cells go 16 levels deep at most.
inline constexpr int kLatticeBits = 16;
inline constexpr std::uint32_t kLatticeSize = 1u << kLatticeBits;
inline constexpr std::uint32_t kNoIndex = 0xffffffffu;

struct PatchRoot {
  // Corners counter-clockwise seen from the front; corners[3] unused for a
  // triangle. A triangle root's corners are its input triangle's vertices in
  // order; a quad root's are (a, b, d, c) for input triangles (a, b, c) and
  // (c, b, d).
  std::array<glm::vec3, 4> corners{};
  std::array<std::uint32_t, 4> vertices{kNoIndex, kNoIndex, kNoIndex, kNoIndex};  // into SceneGeometry::positions
  std::array<std::uint32_t, 2> triangles{kNoIndex, kNoIndex};  // into SceneGeometry::triangles
  glm::vec3 normal{0.0f};  // unit, the front side
  std::uint32_t material = 0;
  std::uint8_t sides = 3;
  // Quads: the base grid is nu x nv cells (nu along corners[0] -> corners[1]).
  // Triangles: nu = the level of the base patches (4^nu of them), nv = 1.
  std::uint16_t nu = 1, nv = 1;

  bool is_quad() const { return sides == 4; }
};

// A cell of a root: a quad cell (corners (a, b), (a+s, b), (a+s, b+s),
// (a, b+s) in lattice units, s = kLatticeSize >> level) or a triangle cell
// ("up": (a, b), (a+s, b), (a, b+s); "down": (a+s, b), (a+s, b+s), (a, b+s)),
// lattice point (a, b) of a triangle root being corners[0] + a/L (c1 - c0) +
// b/L (c2 - c0) with L = kLatticeSize.
struct Cell {
  std::uint32_t root = 0;
  std::uint8_t level = 0;
  bool down = false;
  std::uint32_t a = 0, b = 0;

  std::uint32_t size() const { return kLatticeSize >> level; }
  bool operator==(const Cell&) const = default;
};

struct CellHash {
  std::size_t operator()(const Cell& c) const {
    std::uint64_t h = (static_cast<std::uint64_t>(c.root) << 32) ^ (static_cast<std::uint64_t>(c.level) << 1) ^ c.down;
    h ^= static_cast<std::uint64_t>(c.a) * 0x9e3779b97f4a7c15ull;
    h ^= static_cast<std::uint64_t>(c.b) * 0xc2b2ae3d27d4eb4full;
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

struct PatchMesh {
  std::vector<PatchRoot> roots;
  std::vector<Cell> base_patches;             // in root order
  std::vector<std::uint32_t> triangle_root;   // per SceneGeometry triangle
  float max_patch_size = 0.0f;                // the size used (world units)
  std::size_t quad_roots = 0, triangle_roots = 0;
};

// The automatic patch size for max_patch_size = 0: a tenth of the largest
// side of the scene's bounding box.
float auto_patch_size(const SceneGeometry& geometry);

// Meshes `geometry` (triangles with zero area are skipped by build_scene_geometry).
// `max_patch_size` > 0 in world units (0 = auto_patch_size). Throws
// Error(out_of_memory) when the base patches would exceed the memory cap,
// Error(cancelled) through `progress`.
PatchMesh build_patch_mesh(const SceneGeometry& geometry, float max_patch_size, Progress& progress);

// --- Cell geometry ---

// World-space corners of a cell, counter-clockwise from the front; returns
// the count (3 or 4).
int cell_polygon(const PatchRoot& root, const Cell& cell, std::array<glm::dvec3, 4>& out);
// The four children of a 4-split, in a fixed order.
std::array<Cell, 4> cell_children(const Cell& cell, bool triangle);
// The cell one level up (cell.level > 0).
Cell cell_parent(const Cell& cell, bool triangle);
// Whether `inner` lies in `outer` (same root, inner at least as deep).
bool cell_contains(const Cell& outer, const Cell& inner, bool triangle);
// Lattice coordinates of a cell's corners (same order as cell_polygon).
int cell_lattice_corners(const Cell& cell, bool triangle, std::array<glm::u64vec2, 4>& out);

// The point of a root at lattice coordinates (a, b) (may be fractional).
glm::dvec3 root_point(const PatchRoot& root, double a, double b);

// Lattice coordinates of world point p on the root's plane: the inverse of
// root_point (for quads the inverse bilinear map). Clamped to the root.
glm::dvec2 root_lattice_coordinates(const PatchRoot& root, const glm::dvec3& p);

}  // namespace illum
