#include "core/radiosity/patch_mesh.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include "core/util/error.h"
#include "core/util/memory_limit.h"

namespace illum {
namespace {

// Coplanarity of a triangle pair: normals within ~0.25 degrees and the far
// vertex within 1e-5 of the pair's size off the plane.
constexpr float kCoplanarCos = 0.99999f;
constexpr float kPlaneTolerance = 1e-5f;
constexpr int kMaxTriangleBaseLevel = 10;
constexpr std::uint32_t kMaxGrid = 32768;

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
}

bool convex_quad(const std::array<glm::vec3, 4>& q, const glm::vec3& n) {
  for (int k = 0; k < 4; ++k) {
    const glm::vec3 e0 = q[(k + 1) % 4] - q[k];
    const glm::vec3 e1 = q[(k + 2) % 4] - q[(k + 1) % 4];
    if (glm::dot(glm::cross(e0, e1), n) <= 0.0f) return false;
  }
  return true;
}

}  // namespace

float auto_patch_size(const SceneGeometry& geometry) {
  const glm::vec3 d = geometry.bounds_max - geometry.bounds_min;
  const float side = std::max({d.x, d.y, d.z});
  return side > 0.0f ? side / 10.0f : 1.0f;
}

namespace {

// Triangles by edge, to find each one's neighbours (edges of more than two
// triangles: the first two only).
struct EdgeMap {
  std::unordered_map<std::uint64_t, std::uint32_t> first, second;

  EdgeMap(const SceneGeometry& geometry, Progress& progress) {
    const std::size_t n = geometry.triangles.size();
    first.reserve(n * 3 / 2 + 1);
    for (std::uint32_t t = 0; t < n; ++t) {
      const glm::uvec3& tri = geometry.triangles[t];
      for (int k = 0; k < 3; ++k) {
        const std::uint64_t key = edge_key(tri[k], tri[(k + 1) % 3]);
        auto [it, inserted] = first.emplace(key, t);
        if (!inserted) second.emplace(key, t);
      }
    }
    progress.check_cancelled();
  }

  // The other triangle on edge (a, b) of triangle t, or kNoIndex.
  std::uint32_t other(std::uint32_t a, std::uint32_t b, std::uint32_t t) const {
    const std::uint64_t key = edge_key(a, b);
    if (auto it = first.find(key); it != first.end() && it->second != t) return it->second;
    if (auto it = second.find(key); it != second.end() && it->second != t) return it->second;
    return kNoIndex;
  }
};

struct Partner {
  std::uint32_t triangle = kNoIndex;
  std::array<glm::vec3, 4> quad{};
  std::array<std::uint32_t, 4> vertices{};
};

// Triangle t's best partner for a quad root: across the longest shared edge
// (a rectangle's diagonal), not yet taken, coplanar, of the same material,
// forming a convex quad.
Partner best_partner(const SceneGeometry& geometry, const EdgeMap& edges, const std::vector<std::uint32_t>& taken,
                     std::uint32_t t) {
  const glm::uvec3& tri = geometry.triangles[t];
  const glm::vec3 nt = geometry.face_normals[t];
  Partner best;
  float best_len = -1.0f;
  for (int k = 0; k < 3; ++k) {
    const std::uint32_t va = tri[k], vb = tri[(k + 1) % 3], vc = tri[(k + 2) % 3];
    const std::uint32_t other = edges.other(va, vb, t);
    if (other == kNoIndex || taken[other] != kNoIndex) continue;
    if (geometry.triangle_material[other] != geometry.triangle_material[t]) continue;
    if (glm::dot(geometry.face_normals[other], nt) < kCoplanarCos) continue;
    // The other triangle must run along the shared edge the other way.
    const glm::uvec3& o = geometry.triangles[other];
    std::uint32_t vd = kNoIndex;
    for (int j = 0; j < 3; ++j)
      if (o[j] == vb && o[(j + 1) % 3] == va) vd = o[(j + 2) % 3];
    if (vd == kNoIndex) continue;
    const glm::vec3 pa = geometry.positions[va], pb = geometry.positions[vb];
    const glm::vec3 pc = geometry.positions[vc], pd = geometry.positions[vd];
    const float len = glm::length(pb - pa);
    const float size = std::max(len, glm::length(pc - pd));
    if (std::abs(glm::dot(pd - pa, nt)) > kPlaneTolerance * size) continue;
    // Triangle (vc, va, vb) and (vb, va, vd): quad vc, va, vd, vb.
    const std::array<glm::vec3, 4> quad = {pc, pa, pd, pb};
    if (!convex_quad(quad, nt) || len <= best_len) continue;
    best_len = len;
    best = {other, quad, {vc, va, vd, vb}};
  }
  return best;
}

// A quad root's base grid: cells no larger than `size` on a side.
void set_quad_grid(PatchRoot& root, float size) {
  const std::array<glm::vec3, 4>& q = root.corners;
  const float su = std::max(glm::length(q[1] - q[0]), glm::length(q[2] - q[3]));
  const float sv = std::max(glm::length(q[3] - q[0]), glm::length(q[2] - q[1]));
  root.nu = static_cast<std::uint16_t>(std::clamp<float>(std::ceil(su / size), 1.0f, kMaxGrid));
  root.nv = static_cast<std::uint16_t>(std::clamp<float>(std::ceil(sv / size), 1.0f, kMaxGrid));
}

// A triangle root's base level: 4-splits until no side exceeds `size`.
void set_triangle_level(PatchRoot& root, float size) {
  float longest = 0.0f;
  for (int k = 0; k < 3; ++k) longest = std::max(longest, glm::length(root.corners[(k + 1) % 3] - root.corners[k]));
  int level = 0;
  while (level < kMaxTriangleBaseLevel && longest / static_cast<float>(1 << level) > size) ++level;
  root.nu = static_cast<std::uint16_t>(level);
}

void make_roots(const SceneGeometry& geometry, PatchMesh& mesh, Progress& progress) {
  const std::size_t n = geometry.triangles.size();
  const EdgeMap edges(geometry, progress);
  mesh.triangle_root.assign(n, kNoIndex);
  mesh.roots.reserve(n);
  for (std::uint32_t t = 0; t < n; ++t) {
    if ((t & 4095) == 0) progress.check_cancelled();
    if (mesh.triangle_root[t] != kNoIndex) continue;
    const Partner best = best_partner(geometry, edges, mesh.triangle_root, t);
    PatchRoot root;
    root.material = geometry.triangle_material[t];
    root.normal = geometry.face_normals[t];
    const std::uint32_t index = static_cast<std::uint32_t>(mesh.roots.size());
    if (best.triangle != kNoIndex) {
      root.sides = 4;
      root.corners = best.quad;
      root.vertices = best.vertices;
      root.triangles = {t, best.triangle};
      mesh.triangle_root[best.triangle] = index;
      set_quad_grid(root, mesh.max_patch_size);
      ++mesh.quad_roots;
    } else {
      root.sides = 3;
      const glm::uvec3& tri = geometry.triangles[t];
      for (int k = 0; k < 3; ++k) {
        root.corners[k] = geometry.positions[tri[k]];
        root.vertices[k] = tri[k];
      }
      root.triangles = {t, kNoIndex};
      set_triangle_level(root, mesh.max_patch_size);
      ++mesh.triangle_roots;
    }
    mesh.triangle_root[t] = index;
    mesh.roots.push_back(root);
  }
}

void make_base_patches(PatchMesh& mesh) {
  std::uint64_t count = 0;
  for (const PatchRoot& r : mesh.roots)
    count += r.is_quad() ? static_cast<std::uint64_t>(r.nu) * r.nv : (1ull << (2 * r.nu));
  check_memory(count, sizeof(Cell) * 4, "render.radiosity.max_patch_size",
               "the base patches (" + std::to_string(count) + " of size " + std::to_string(mesh.max_patch_size) + ")");
  mesh.base_patches.reserve(count);
  for (std::uint32_t ri = 0; ri < mesh.roots.size(); ++ri) {
    const PatchRoot& r = mesh.roots[ri];
    if (r.is_quad()) {
      for (std::uint32_t j = 0; j < r.nv; ++j)
        for (std::uint32_t i = 0; i < r.nu; ++i) mesh.base_patches.push_back({ri, 0, false, i * kLatticeSize, j * kLatticeSize});
      continue;
    }
    // Breadth-first 4-splits down to the base level.
    std::vector<Cell> cells = {Cell{ri, 0, false, 0, 0}};
    for (int l = 0; l < r.nu; ++l) {
      std::vector<Cell> next;
      next.reserve(cells.size() * 4);
      for (const Cell& c : cells)
        for (const Cell& ch : cell_children(c, true)) next.push_back(ch);
      cells.swap(next);
    }
    mesh.base_patches.insert(mesh.base_patches.end(), cells.begin(), cells.end());
  }
}

}  // namespace

PatchMesh build_patch_mesh(const SceneGeometry& geometry, float max_patch_size, Progress& progress) {
  if (!(max_patch_size >= 0.0f) || !std::isfinite(max_patch_size))
    throw Error(Status::invalid_argument, "render.radiosity.max_patch_size",
                "must be a finite number >= 0, not " + std::to_string(max_patch_size));
  PatchMesh mesh;
  mesh.max_patch_size = max_patch_size > 0.0f ? max_patch_size : auto_patch_size(geometry);
  check_memory(geometry.triangles.size(), sizeof(PatchRoot) + 2 * sizeof(std::uint32_t) + 48, "radiosity",
               "the patch roots");
  make_roots(geometry, mesh, progress);
  make_base_patches(mesh);
  return mesh;
}

glm::dvec3 root_point(const PatchRoot& root, double a, double b) {
  const glm::dvec3 c0(root.corners[0]), c1(root.corners[1]), c2(root.corners[2]), c3(root.corners[3]);
  if (!root.is_quad()) {
    const double s = a / kLatticeSize, t = b / kLatticeSize;
    return c0 + s * (c1 - c0) + t * (c2 - c0);
  }
  const double s = a / (static_cast<double>(root.nu) * kLatticeSize);
  const double t = b / (static_cast<double>(root.nv) * kLatticeSize);
  return (1 - s) * (1 - t) * c0 + s * (1 - t) * c1 + s * t * c2 + (1 - s) * t * c3;
}

int cell_lattice_corners(const Cell& cell, bool triangle, std::array<glm::u64vec2, 4>& out) {
  const std::uint64_t a = cell.a, b = cell.b, s = cell.size();
  if (!triangle) {
    out = {glm::u64vec2(a, b), glm::u64vec2(a + s, b), glm::u64vec2(a + s, b + s), glm::u64vec2(a, b + s)};
    return 4;
  }
  if (!cell.down) out = {glm::u64vec2(a, b), glm::u64vec2(a + s, b), glm::u64vec2(a, b + s), glm::u64vec2(0)};
  else out = {glm::u64vec2(a + s, b), glm::u64vec2(a + s, b + s), glm::u64vec2(a, b + s), glm::u64vec2(0)};
  return 3;
}

int cell_polygon(const PatchRoot& root, const Cell& cell, std::array<glm::dvec3, 4>& out) {
  std::array<glm::u64vec2, 4> l;
  const int n = cell_lattice_corners(cell, !root.is_quad(), l);
  for (int k = 0; k < n; ++k) out[k] = root_point(root, static_cast<double>(l[k].x), static_cast<double>(l[k].y));
  return n;
}

std::array<Cell, 4> cell_children(const Cell& c, bool triangle) {
  const std::uint8_t l = static_cast<std::uint8_t>(c.level + 1);
  const std::uint32_t h = c.size() / 2;
  const std::uint32_t a = c.a, b = c.b;
  if (!triangle)
    return {Cell{c.root, l, false, a, b}, Cell{c.root, l, false, a + h, b}, Cell{c.root, l, false, a, b + h},
            Cell{c.root, l, false, a + h, b + h}};
  if (!c.down)
    return {Cell{c.root, l, false, a, b}, Cell{c.root, l, false, a + h, b}, Cell{c.root, l, false, a, b + h},
            Cell{c.root, l, true, a, b}};
  return {Cell{c.root, l, true, a + h, b}, Cell{c.root, l, true, a + h, b + h}, Cell{c.root, l, true, a, b + h},
          Cell{c.root, l, false, a + h, b + h}};
}

Cell cell_parent(const Cell& c, bool triangle) {
  const std::uint32_t s = c.size() * 2;
  const std::uint32_t h = c.size();
  Cell p{c.root, static_cast<std::uint8_t>(c.level - 1), false, c.a - c.a % s, c.b - c.b % s};
  if (triangle) {
    const std::uint32_t da = c.a - p.a, db = c.b - p.b;
    // Children of an up cell: up at (0,0), (h,0), (0,h) and down at (0,0);
    // of a down cell: down at (h,0), (h,h), (0,h) and up at (h,h).
    p.down = c.down ? !(da == 0 && db == 0) : (da == h && db == h);
  }
  return p;
}

bool cell_contains(const Cell& outer, const Cell& inner, bool triangle) {
  if (outer.root != inner.root || inner.level < outer.level) return false;
  Cell c = inner;
  while (c.level > outer.level) c = cell_parent(c, triangle);
  return c == outer;
}

glm::dvec2 root_lattice_coordinates(const PatchRoot& root, const glm::dvec3& p) {
  // Work in the root's plane, dropping the normal's largest axis.
  const glm::dvec3 n(root.normal);
  const glm::dvec3 an = glm::abs(n);
  const int drop = an.x > an.y ? (an.x > an.z ? 0 : 2) : (an.y > an.z ? 1 : 2);
  const int i0 = (drop + 1) % 3, i1 = (drop + 2) % 3;
  auto flat = [&](const glm::dvec3& v) { return glm::dvec2(v[i0], v[i1]); };
  const glm::dvec2 q = flat(p);
  const glm::dvec2 c0 = flat(glm::dvec3(root.corners[0])), c1 = flat(glm::dvec3(root.corners[1]));
  const glm::dvec2 c2 = flat(glm::dvec3(root.corners[2])), c3 = flat(glm::dvec3(root.corners[3]));
  auto cross2 = [](const glm::dvec2& x, const glm::dvec2& y) { return x.x * y.y - x.y * y.x; };
  if (!root.is_quad()) {
    const glm::dvec2 e1 = c1 - c0, e2 = c2 - c0, d = q - c0;
    const double det = cross2(e1, e2);
    double s = det != 0.0 ? cross2(d, e2) / det : 0.0;
    double t = det != 0.0 ? cross2(e1, d) / det : 0.0;
    s = std::clamp(s, 0.0, 1.0);
    t = std::clamp(t, 0.0, 1.0 - s);
    return {s * kLatticeSize, t * kLatticeSize};
  }
  // Inverse bilinear map: q = c0 + s e + t f + s t g; eliminate s to get a
  // quadratic in t (Quilez's formulation).
  const glm::dvec2 e = c1 - c0, f = c3 - c0, g = c0 - c1 + c2 - c3, h = q - c0;
  const double k2 = cross2(g, f), k1 = cross2(e, f) + cross2(h, g), k0 = cross2(h, e);
  double t;
  if (std::abs(k2) < 1e-12 * std::max(1.0, std::abs(k1))) {
    t = k1 != 0.0 ? -k0 / k1 : 0.0;
  } else {
    const double disc = std::sqrt(std::max(0.0, k1 * k1 - 4.0 * k0 * k2));
    const double t1 = (-k1 - disc) / (2.0 * k2), t2 = (-k1 + disc) / (2.0 * k2);
    t = (t1 >= -1e-6 && t1 <= 1.0 + 1e-6) ? t1 : t2;
  }
  const glm::dvec2 den = e + g * t;
  const double s = std::abs(den.x) > std::abs(den.y) ? (h.x - f.x * t) / den.x : (den.y != 0.0 ? (h.y - f.y * t) / den.y : 0.0);
  return {std::clamp(s, 0.0, 1.0) * root.nu * kLatticeSize, std::clamp(t, 0.0, 1.0) * root.nv * kLatticeSize};
}

}  // namespace illum
