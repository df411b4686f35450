#include "core/radiosity/vertex_brightness.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/util/memory_limit.h"
#include "core/util/parallel.h"

namespace illum {
namespace {

struct NodeKey {
  std::uint32_t root;
  std::uint32_t a, b;
  bool operator==(const NodeKey&) const = default;
};
struct NodeKeyHash {
  std::size_t operator()(const NodeKey& k) const {
    std::uint64_t h = static_cast<std::uint64_t>(k.root) * 0x9e3779b97f4a7c15ull;
    h ^= (static_cast<std::uint64_t>(k.a) << 32 | k.b) * 0xc2b2ae3d27d4eb4full;
    return static_cast<std::size_t>(h ^ (h >> 31));
  }
};
using NodeMap = std::unordered_map<NodeKey, std::uint32_t, NodeKeyHash>;  // node -> index

NodeKey key_of(std::uint32_t root, const glm::u64vec2& l) {
  return {root, static_cast<std::uint32_t>(l.x), static_cast<std::uint32_t>(l.y)};
}

// Records, for edge l0-l1 of a leaf, the nodes strictly inside it, each to be
// set to the mean of the two ends of its half-edge (linear interpolation by
// bisection). A node exists strictly inside only if the midpoint does (the
// neighbour across the edge is subdivided there), so bisecting finds them all.
void fix_edge(const NodeMap& nodes, std::uint32_t root, glm::u64vec2 l0, glm::u64vec2 l1, std::uint32_t n0,
              std::uint32_t n1, std::vector<std::array<std::uint32_t, 3>>& ops) {
  const std::uint64_t ax = l0.x + l1.x, ay = l0.y + l1.y;
  if ((ax & 1) || (ay & 1)) return;
  const glm::u64vec2 mid(ax / 2, ay / 2);
  if (mid == l0 || mid == l1) return;
  auto it = nodes.find(key_of(root, mid));
  if (it == nodes.end()) return;
  ops.push_back({it->second, n0, n1});
  fix_edge(nodes, root, l0, mid, n0, it->second, ops);
  fix_edge(nodes, root, mid, l1, it->second, n1, ops);
}

// Which of cell_children(c) holds lattice point (x, y).
int child_containing(const Cell& c, bool triangle, double x, double y) {
  const double s = c.size(), h = s / 2;
  const double lx = x - c.a, ly = y - c.b;
  if (!triangle) return (lx >= h ? 1 : 0) + (ly >= h ? 2 : 0);
  if (!c.down) {
    if (lx >= h) return 1;
    if (ly >= h) return 2;
    return lx + ly < h ? 0 : 3;
  }
  if (ly < h) return 0;
  if (lx < h) return 2;
  return lx + ly >= s + h ? 1 : 3;
}

// Bit k of out[r]: edge k of root r (corner k to corner k + 1) is open, no
// other root having an edge between the same two input vertices: a room's
// wall meeting the floor at a corner, the open front of a box, a block
// standing on the floor; not a seam inside a smooth mesh.
std::vector<std::uint8_t> open_root_edges(const PatchMesh& pm, std::size_t vertex_count) {
  auto key = [](std::uint32_t a, std::uint32_t b) {
    return static_cast<std::uint64_t>(std::min(a, b)) << 32 | std::max(a, b);
  };
  auto valid = [&](std::uint32_t a, std::uint32_t b) { return a < vertex_count && b < vertex_count && a != b; };
  std::unordered_map<std::uint64_t, int> count;
  for (const PatchRoot& r : pm.roots)
    for (int k = 0; k < r.sides; ++k)
      if (valid(r.vertices[k], r.vertices[(k + 1) % r.sides])) ++count[key(r.vertices[k], r.vertices[(k + 1) % r.sides])];
  std::vector<std::uint8_t> out(pm.roots.size(), 0);
  for (std::size_t ri = 0; ri < pm.roots.size(); ++ri) {
    const PatchRoot& r = pm.roots[ri];
    for (int k = 0; k < r.sides; ++k) {
      const std::uint32_t a = r.vertices[k], b = r.vertices[(k + 1) % r.sides];
      if (!valid(a, b) || count[key(a, b)] == 1) out[ri] |= static_cast<std::uint8_t>(1u << k);
    }
  }
  return out;
}

// Whether lattice point l of root r lies on one of the edges in `open` (bits
// as open_root_edges').
bool on_open_edge(const PatchRoot& r, std::uint8_t open, const glm::u64vec2& l) {
  const std::uint64_t L = kLatticeSize;
  if (!r.is_quad())
    return ((open & 1) && l.y == 0) || ((open & 2) && l.x + l.y == L) || ((open & 4) && l.x == 0);
  const std::uint64_t U = L * r.nu, V = L * r.nv;
  return ((open & 1) && l.y == 0) || ((open & 2) && l.x == U) || ((open & 4) && l.y == V) ||
         ((open & 8) && l.x == 0);
}

}  // namespace

VertexBrightness::VertexBrightness(const RadiosityMesh& mesh, std::size_t vertex_count, Progress& progress) {
  const PatchMesh& pm = mesh.patches;
  check_memory(mesh.leaves.size(), 4 * (sizeof(Rgb) + sizeof(NodeKey) + 3 * sizeof(std::uint32_t) + 32), "radiosity",
               "the vertex brightness");
  root_first_base_.assign(pm.roots.size(), kNoIndex);
  for (std::uint32_t i = static_cast<std::uint32_t>(pm.base_patches.size()); i-- > 0;)
    root_first_base_[pm.base_patches[i].root] = i;

  // Nodes: the distinct corners of the leaves.
  NodeMap nodes;
  nodes.reserve(mesh.leaves.size() * 2);
  leaf_nodes_.assign(mesh.leaves.size() * 4, kNoIndex);
  std::array<glm::u64vec2, 4> l;
  for (std::size_t i = 0; i < mesh.leaves.size(); ++i) {
    if ((i & 4095) == 0) progress.check_cancelled();
    const Cell& c = mesh.element_cell[mesh.leaves[i]];
    const int n = cell_lattice_corners(c, !pm.roots[c.root].is_quad(), l);
    for (int k = 0; k < n; ++k)
      leaf_nodes_[4 * i + k] = nodes.emplace(key_of(c.root, l[k]), static_cast<std::uint32_t>(nodes.size())).first->second;
  }
  node_count_ = nodes.size();
  nodes_.assign(node_count_, Node{});
  for (const auto& [k, n] : nodes) nodes_[n] = Node{k.root, k.a, k.b};
  // Nodes on open root edges (extrapolated by update).
  const std::vector<std::uint8_t> open = open_root_edges(pm, vertex_count);
  node_open_.assign(node_count_, 0);
  for (const auto& [k, n] : nodes)
    if (open[k.root] && on_open_edge(pm.roots[k.root], open[k.root], glm::u64vec2(k.a, k.b))) node_open_[n] = 1;
  // Root corners that are input vertices.
  auto root_corner = [&](const PatchRoot& r, int k) {
    const std::uint64_t L = kLatticeSize;
    if (!r.is_quad()) return k == 0 ? glm::u64vec2(0, 0) : k == 1 ? glm::u64vec2(L, 0) : glm::u64vec2(0, L);
    const std::uint64_t U = L * r.nu, V = L * r.nv;
    return k == 0 ? glm::u64vec2(0, 0) : k == 1 ? glm::u64vec2(U, 0) : k == 2 ? glm::u64vec2(U, V) : glm::u64vec2(0, V);
  };
  for (std::uint32_t ri = 0; ri < pm.roots.size(); ++ri) {
    const PatchRoot& r = pm.roots[ri];
    for (int k = 0; k < r.sides; ++k) {
      auto it = nodes.find(key_of(ri, root_corner(r, k)));
      if (it != nodes.end() && r.vertices[k] < vertex_count) vertex_nodes_.push_back({it->second, r.vertices[k]});
    }
  }
  // T-vertices, larger leaves first so that a leaf's corners are final when
  // its edges are interpolated.
  std::vector<std::uint32_t> order(mesh.leaves.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
    return mesh.element_cell[mesh.leaves[x]].level < mesh.element_cell[mesh.leaves[y]].level;
  });
  for (std::size_t i = 0; i < order.size(); ++i) {
    if ((i & 4095) == 0) progress.check_cancelled();
    const Cell& c = mesh.element_cell[mesh.leaves[order[i]]];
    const int n = cell_lattice_corners(c, !pm.roots[c.root].is_quad(), l);
    const std::uint32_t* ln = &leaf_nodes_[4 * static_cast<std::size_t>(order[i])];
    for (int k = 0; k < n; ++k) fix_edge(nodes, c.root, l[k], l[(k + 1) % n], ln[k], ln[(k + 1) % n], t_ops_);
  }
  node_t_.assign(node_count_, 0);
  for (const auto& op : t_ops_) node_t_[op[0]] = 1;
  leaf_slot_.assign(mesh.hierarchy.element_count(), kNoIndex);
  for (std::size_t i = 0; i < mesh.leaves.size(); ++i) leaf_slot_[mesh.leaves[i]] = static_cast<std::uint32_t>(i);
  vertices_.assign(vertex_count, Rgb(0.0f));
  corners_.assign(mesh.leaves.size() * 4, Rgb(0.0f));
}

void VertexBrightness::update(const RadiosityMesh& mesh, std::span<const Rgb> brightness) {
  const RadiosityHierarchy& h = mesh.hierarchy;
  // Leaf corners: area-weighted means.
  std::vector<glm::dvec4> node(node_count_, glm::dvec4(0.0));  // (sum A B, sum A)
  for (std::size_t i = 0; i < mesh.leaves.size(); ++i) {
    const std::uint32_t e = mesh.leaves[i];
    const glm::dvec4 w(static_cast<double>(h.area[e]) * glm::dvec3(brightness[e]), h.area[e]);
    for (int k = 0; k < 4; ++k)
      if (leaf_nodes_[4 * i + k] != kNoIndex) node[leaf_nodes_[4 * i + k]] += w;
  }
  // Input vertices over every root sharing them.
  std::vector<glm::dvec4> vw(vertices_.size(), glm::dvec4(0.0));
  for (const auto& [n, v] : vertex_nodes_) vw[v] += node[n];
  for (std::size_t v = 0; v < vertices_.size(); ++v)
    vertices_[v] = vw[v].w > 0.0 ? Rgb(glm::dvec3(vw[v]) / vw[v].w) : Rgb(0.0f);
  std::vector<Rgb> value(node_count_);
  for (std::size_t n = 0; n < node_count_; ++n) value[n] = node[n].w > 0.0 ? Rgb(glm::dvec3(node[n]) / node[n].w) : Rgb(0.0f);
  for (const auto& [n, v] : vertex_nodes_) value[n] = vertices_[v];
  extrapolate_open_edges(mesh, brightness, value);
  set_nodes(value);
}

void VertexBrightness::set_nodes(std::span<const Rgb> node_values) {
  std::vector<Rgb> value(node_values.begin(), node_values.end());
  for (const auto& [n, a, b] : t_ops_) value[n] = 0.5f * (value[a] + value[b]);
  for (std::size_t i = 0; i < leaf_nodes_.size(); ++i)
    corners_[i] = leaf_nodes_[i] != kNoIndex ? value[leaf_nodes_[i]] : Rgb(0.0f);
}

// The nodes on open edges: the mean of the leaves touching such a node is the
// brightness half a leaf inside the edge, not at it, which biases the edge by
// the brightness's slope across the leaf (a concave corner reads dark where
// the indirect light rises into it, the open front of a box bright where it
// falls off). Instead each leaf touching an open edge shifts its corners on
// it by one amount so that its corners' mean (the mean of its bilinear or
// linear interpolant) is the leaf's own brightness: linear extrapolation from
// its inner corners, exact for brightness linear over the leaf; a node takes
// the area-weighted mean of its leaves' proposals, an input vertex that of
// all its nodes'. Leaves with no inner corner keep the means; values are
// clamped at 0.
void VertexBrightness::extrapolate_open_edges(const RadiosityMesh& mesh, std::span<const Rgb> brightness,
                                              std::vector<Rgb>& value) const {
  const RadiosityHierarchy& h = mesh.hierarchy;
  std::vector<glm::dvec4> proposal(node_count_, glm::dvec4(0.0));  // (sum A v, sum A)
  for (std::size_t i = 0; i < mesh.leaves.size(); ++i) {
    const std::uint32_t* ln = &leaf_nodes_[4 * i];
    int corners = 0, on_edge = 0;
    glm::dvec3 sum(0.0), edge_sum(0.0);
    for (int k = 0; k < 4 && ln[k] != kNoIndex; ++k, ++corners) {
      sum += glm::dvec3(value[ln[k]]);
      if (node_open_[ln[k]]) {
        edge_sum += glm::dvec3(value[ln[k]]);
        ++on_edge;
      }
    }
    if (on_edge == 0 || on_edge == corners) continue;
    const std::uint32_t e = mesh.leaves[i];
    const glm::dvec3 shift = (static_cast<double>(corners) * glm::dvec3(brightness[e]) - sum) / static_cast<double>(on_edge);
    for (int k = 0; k < corners; ++k)
      if (node_open_[ln[k]]) proposal[ln[k]] += glm::dvec4(static_cast<double>(h.area[e]) * (glm::dvec3(value[ln[k]]) + shift), h.area[e]);
  }
  std::vector<glm::dvec4> at_vertex(vertices_.size(), glm::dvec4(0.0));
  for (const auto& [n, v] : vertex_nodes_) at_vertex[v] += proposal[n];
  for (const auto& [n, v] : vertex_nodes_) proposal[n] = at_vertex[v];
  for (std::size_t n = 0; n < node_count_; ++n)
    if (proposal[n].w > 0.0) value[n] = glm::max(Rgb(glm::dvec3(proposal[n]) / proposal[n].w), Rgb(0.0f));
}

std::vector<Rgb> VertexBrightness::leaf_means(const RadiosityMesh& mesh) const {
  std::vector<Rgb> out(mesh.hierarchy.element_count(), Rgb(0.0f));
  for (std::size_t i = 0; i < mesh.leaves.size(); ++i) {
    const int corners = leaf_nodes_[4 * i + 3] == kNoIndex ? 3 : 4;
    Rgb sum(0.0f);
    for (int k = 0; k < corners; ++k) sum += corners_[4 * i + k];
    out[mesh.leaves[i]] = sum / static_cast<float>(corners);
  }
  return out;
}

std::vector<Rgb> VertexBrightness::pool_shared_vertices(const RadiosityMesh& mesh, std::span<const Rgb> node_values,
                                                        float min_cos) const {
  std::vector<Rgb> out(node_values.begin(), node_values.end());
  std::vector<std::pair<std::uint32_t, std::uint32_t>> by_vertex;  // (input vertex, node)
  by_vertex.reserve(vertex_nodes_.size());
  for (const auto& [n, v] : vertex_nodes_) by_vertex.emplace_back(v, n);
  std::sort(by_vertex.begin(), by_vertex.end());
  for (std::size_t i = 0; i < by_vertex.size();) {
    std::size_t end = i;
    while (end < by_vertex.size() && by_vertex[end].first == by_vertex[i].first) ++end;
    for (std::size_t j = i; j < end; ++j) {
      const std::uint32_t n = by_vertex[j].second;
      const glm::vec3 normal = mesh.patches.roots[nodes_[n].root].normal;
      glm::dvec3 sum(0.0);
      int count = 0;
      for (std::size_t k = i; k < end; ++k) {
        const std::uint32_t m = by_vertex[k].second;
        if (glm::dot(normal, mesh.patches.roots[nodes_[m].root].normal) < min_cos) continue;
        sum += glm::dvec3(node_values[m]);
        ++count;
      }
      out[n] = Rgb(sum / static_cast<double>(count));
    }
    i = end;
  }
  return out;
}

std::vector<float> VertexBrightness::node_leaf_areas(const RadiosityMesh& mesh) const {
  std::vector<float> out(node_count_, 0.0f);
  for (std::size_t i = 0; i < leaf_nodes_.size(); ++i)
    if (leaf_nodes_[i] != kNoIndex)
      out[leaf_nodes_[i]] = std::max(out[leaf_nodes_[i]], mesh.hierarchy.area[mesh.leaves[i / 4]]);
  return out;
}

std::vector<Rgb> VertexBrightness::smooth_nodes(const RadiosityMesh& mesh, std::span<const Rgb> node_values,
                                                std::span<const std::uint8_t> smooth) const {
  std::vector<Rgb> value(node_values.begin(), node_values.end());
  for (const auto& [n, a, b] : t_ops_) value[n] = 0.5f * (value[a] + value[b]);
  std::vector<glm::dvec4> sum(node_count_, glm::dvec4(0.0));  // (sum A mean, sum A)
  for (std::size_t i = 0; i < mesh.leaves.size(); ++i) {
    const std::uint32_t* ln = &leaf_nodes_[4 * i];
    glm::dvec3 mean(0.0);
    int corners = 0;
    for (; corners < 4 && ln[corners] != kNoIndex; ++corners) mean += glm::dvec3(value[ln[corners]]);
    const double area = mesh.hierarchy.area[mesh.leaves[i]];
    const glm::dvec4 w(area * mean / static_cast<double>(corners), area);
    for (int k = 0; k < corners; ++k) sum[ln[k]] += w;
  }
  for (std::size_t n = 0; n < node_count_; ++n)
    if (smooth[n] && !node_open_[n] && sum[n].w > 0.0) value[n] = Rgb(glm::dvec3(sum[n]) / sum[n].w);
  return value;
}

VertexBrightness::Location VertexBrightness::locate(const RadiosityMesh& mesh, std::uint32_t root,
                                                    const glm::vec3& p) const {
  const PatchMesh& pm = mesh.patches;
  const RadiosityHierarchy& h = mesh.hierarchy;
  const PatchRoot& r = pm.roots[root];
  const bool tri = !r.is_quad();
  const glm::dvec2 q = root_lattice_coordinates(r, glm::dvec3(p));
  // The base patch holding q.
  std::uint32_t base;
  if (!tri) {
    const std::uint32_t i = std::min<std::uint32_t>(static_cast<std::uint32_t>(q.x / kLatticeSize), r.nu - 1u);
    const std::uint32_t j = std::min<std::uint32_t>(static_cast<std::uint32_t>(q.y / kLatticeSize), r.nv - 1u);
    base = root_first_base_[root] + j * r.nu + i;
  } else {
    Cell c{root, 0, false, 0, 0};
    std::uint32_t index = 0;
    for (int level = 0; level < r.nu; ++level) {
      const int k = child_containing(c, true, q.x, q.y);
      c = cell_children(c, true)[k];
      index = index * 4 + static_cast<std::uint32_t>(k);
    }
    base = root_first_base_[root] + index;
  }
  std::uint32_t e = h.receivers[base];
  while (h.child_count[e] > 0) e = h.first_child[e] + child_containing(mesh.element_cell[e], tri, q.x, q.y);
  const Cell& c = mesh.element_cell[e];
  Location l;
  l.corners = 4 * leaf_slot_[e];
  const double s = c.size();
  const double x = std::clamp((q.x - c.a) / s, 0.0, 1.0), y = std::clamp((q.y - c.b) / s, 0.0, 1.0);
  if (!tri) {
    // Bilinear over corners (0,0), (1,0), (1,1), (0,1).
    l.w[0] = static_cast<float>((1 - x) * (1 - y));
    l.w[1] = static_cast<float>(x * (1 - y));
    l.w[2] = static_cast<float>(x * y);
    l.w[3] = static_cast<float>((1 - x) * y);
  } else if (!c.down) {
    // Corners (0,0), (1,0), (0,1).
    l.w[0] = static_cast<float>(std::max(0.0, 1 - x - y));
    l.w[1] = static_cast<float>(x);
    l.w[2] = static_cast<float>(y);
  } else {
    // Corners (1,0), (1,1), (0,1): weights 1 - y, x + y - 1, 1 - x.
    l.w[0] = static_cast<float>(1 - y);
    l.w[1] = static_cast<float>(std::max(0.0, x + y - 1));
    l.w[2] = static_cast<float>(1 - x);
  }
  return l;
}

std::size_t VertexBrightness::memory_bytes() const {
  return root_first_base_.capacity() * 4 + leaf_slot_.capacity() * 4 + corners_.capacity() * sizeof(Rgb) +
         vertices_.capacity() * sizeof(Rgb) + leaf_nodes_.capacity() * 4 + vertex_nodes_.capacity() * 8 +
         t_ops_.capacity() * 12 + node_open_.capacity() + nodes_.capacity() * sizeof(Node) + node_t_.capacity();
}

}  // namespace illum
