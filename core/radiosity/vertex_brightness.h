#pragma once
// Step 4 of the seed's radiosity: "compute patch vertex brightness as
// weighted averages of patch brightness levels. Then use Gouraud shading to
// smooth by interpolation (bilinear interpolation for quadrilateral
// patches)."
//
// A vertex's brightness is the area-weighted average of the leaves that have
// it as a corner; the corners of a root that are input vertices average over
// every root sharing that vertex, so a smooth mesh stays smooth across its
// triangles. A T-vertex (a small leaf's corner inside the edge of a larger
// neighbour) takes the value interpolated along that edge, so brightness has
// no cracks where refinement levels meet. On an open edge (a root's edge no
// other root shares: where a wall meets the floor, the open front of a box,
// a block's foot) a mean of the leaves is the brightness half a leaf inside,
// so there the corners are extrapolated instead (extrapolate_open_edges).
// A point is then interpolated from its leaf's corners: bilinearly in quads,
// linearly in triangles. The input vertices' values (input_vertices, the
// bake's) stay the plain area-weighted means.
#include <array>
#include <cstdint>
#include <utility>
#include <span>
#include <vector>

#include "core/radiosity/radiosity_mesh.h"

namespace illum {

class VertexBrightness {
 public:
  VertexBrightness() = default;
  // The layout, once per mesh: which leaf corners are the same vertex, which
  // are input vertices, which are T-vertices. `vertex_count` is the number of
  // SceneGeometry positions. Throws Error(cancelled) through `progress`.
  VertexBrightness(const RadiosityMesh& mesh, std::size_t vertex_count, Progress& progress);

  // The values for a solution: `brightness` per element of mesh.hierarchy.
  void update(const RadiosityMesh& mesh, std::span<const Rgb> brightness);

  // Where a point lies in the mesh: the four corner values of its leaf
  // (offset into the corner table) and their interpolation weights. It
  // depends on the mesh only, not on the solution, so a view's points can be
  // located once and shaded again after every re-solve.
  struct Location {
    static constexpr std::uint32_t kNone = 0xffffffffu;  // nothing there (background)
    std::uint32_t corners = kNone;
    float w[4] = {0.0f, 0.0f, 0.0f, 0.0f};  // w[3] is 0 in a triangular leaf
  };
  Location locate(const RadiosityMesh& mesh, std::uint32_t root, const glm::vec3& p) const;
  // The interpolated brightness at a located point (corners != kNone).
  Rgb at(const Location& l) const {
    const Rgb* v = &corners_[l.corners];
    return l.w[0] * v[0] + l.w[1] * v[1] + l.w[2] * v[2] + l.w[3] * v[3];
  }
  // The interpolated brightness at world point p on root `root`.
  Rgb at(const RadiosityMesh& mesh, std::uint32_t root, const glm::vec3& p) const { return at(locate(mesh, root, p)); }

  // Per SceneGeometry position: the area-weighted average brightness of the
  // leaves touching it (0 for a vertex no patch uses).
  const std::vector<Rgb>& input_vertices() const { return vertices_; }

  // --- The nodes (the distinct leaf corners), for a display that computes
  // its own value per node (the final gather, final_gather.h) ---
  struct Node {
    std::uint32_t root = 0;
    std::uint32_t a = 0, b = 0;  // lattice coordinates on the root
  };
  std::size_t node_count() const { return nodes_.size(); }
  const Node& node(std::size_t n) const { return nodes_[n]; }
  // Whether node n is a T-vertex: set_nodes gives it the value interpolated
  // along the larger neighbour's edge, whatever is given for it.
  bool node_is_t_vertex(std::size_t n) const { return node_t_[n] != 0; }
  // Whether node n lies on an open root edge (open_root_edges: a wall meeting
  // the floor, the open front of a box).
  bool node_on_open_edge(std::size_t n) const { return node_open_[n] != 0; }
  // The leaf (index into mesh.leaves) a located point lies in.
  static std::uint32_t leaf_of(const Location& l) { return l.corners / 4; }
  // Per element of mesh.hierarchy: a leaf's mean corner value (the mean of
  // its interpolant), 0 for the others.
  std::vector<Rgb> leaf_means(const RadiosityMesh& mesh) const;
  // One pass of a low-pass filter over the nodes with smooth[n] != 0 (and
  // not on an open root edge, whose mean over the leaves inside would pull
  // them half a leaf in): each takes the area-weighted mean, over the leaves
  // touching it, of each leaf's mean corner value (T-vertices first set from
  // their edges).
  std::vector<Rgb> smooth_nodes(const RadiosityMesh& mesh, std::span<const Rgb> node_values,
                                std::span<const std::uint8_t> smooth) const;
  // Node values pooled over the roots sharing an input vertex: each node at
  // an input vertex takes the mean of the values of the nodes there whose
  // roots' normals are within acos(min_cos) of its own (a smooth mesh's
  // triangles, not a box's two walls meeting at a corner).
  std::vector<Rgb> pool_shared_vertices(const RadiosityMesh& mesh, std::span<const Rgb> node_values,
                                        float min_cos) const;
  // Per node, the largest area of the leaves touching it.
  std::vector<float> node_leaf_areas(const RadiosityMesh& mesh) const;
  // The corner values from one value per node (T-vertices interpolated as
  // update does); input_vertices() is left as it is.
  void set_nodes(std::span<const Rgb> node_values);

  std::size_t memory_bytes() const;

 private:
  std::vector<Node> nodes_;              // per node, where it is
  std::vector<std::uint8_t> node_t_;     // per node: a T-vertex
  std::vector<std::uint32_t> root_first_base_;  // per root, its first base patch
  std::vector<std::uint32_t> leaf_slot_;        // per element, index into corners_ / 4
  std::vector<Rgb> corners_;                    // 4 per leaf, in cell_lattice_corners order
  std::vector<Rgb> vertices_;
  std::size_t node_count_ = 0;                  // distinct leaf corners
  std::vector<std::uint32_t> leaf_nodes_;       // 4 per leaf (kNoIndex past a triangle's third)
  std::vector<std::pair<std::uint32_t, std::uint32_t>> vertex_nodes_;  // (node, input vertex)
  std::vector<std::array<std::uint32_t, 3>> t_ops_;  // node <- mean of two nodes, in order
  std::vector<std::uint8_t> node_open_;  // per node: on an open root edge (open_root_edges)
  void extrapolate_open_edges(const RadiosityMesh& mesh, std::span<const Rgb> brightness,
                              std::vector<Rgb>& value) const;
};

}  // namespace illum
