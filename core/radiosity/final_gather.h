#pragma once
// The two-pass display's second pass as a final gather (issue 13): the
// interreflected light at each node of the display's interpolant (the
// distinct leaf corners, vertex_brightness.h) is rho times the mean, over
// cosine-distributed rays from the node, of the solution seen where each ray
// lands, instead of the solution's own value at the node. The solution's
// errors at a receiver (a link to an element coarser than the light it
// carries, the interpolation of piecewise-constant leaves into concave
// corners) are then seen only one bounce later, averaged over the
// hemisphere: the "final gather" of Lischinski, Tampieri and Greenberg
// (1992) and of Reichert's and Smits' two-pass radiosity, here at the
// interpolant's nodes so that it is view-independent and computed once per
// mesh.
//
// The rays depend on the geometry only: what each node's rays hit (a leaf of
// the mesh, with the share of the node's rays that landed in it) is kept, so
// a new solution (a kd or emission edit, a re-solve) is re-weighted as a
// sparse sum, with no ray cast. The value a ray carries is the hit leaf's
// own brightness (constant over the leaf, the solution's piecewise-constant
// answer), minus what the display adds per pixel there (the emitters'
// emission when they are gathered as area lights); a ray that escapes or
// meets a back face carries nothing, as a one-sided patch's back sends no
// light. A uniform solution in a closed scene gathers exactly itself (every
// ray lands on a front face), so the furnace stays exact.
//
// Directions: a stratified grid of side x side cells over the unit square,
// each cell's point jittered by a hash of the node's position on its root and
// the cell (a fixed sequence per node: no random state shared between tasks),
// mapped to the hemisphere by Shirley and Chiu's concentric map and Malley's
// method (cosine-distributed). Nodes are gathered in chunks by parallel_for,
// each chunk written by one task and joined in chunk order: the same for any
// thread count.
#include <cstdint>
#include <span>
#include <vector>

#include "core/radiosity/radiosity_mesh.h"
#include "core/radiosity/vertex_brightness.h"
#include "core/raytrace/ray_scene.h"

namespace illum {

class FinalGather {
 public:
  struct Settings {
    int side = 8;         // the pilot: side x side rays per node
    int min_side = 4, max_side = 48;  // the largest side: at a node of leaves the size of a base patch
    // The pilot's side is doubled, up to the node's largest (max_side scaled
    // by its leaves' size over the patch size, at least min_side), while the
    // importance's error is above `error`.
    double error = 0.02;  // the relative standard error of the importance's mean aimed at
    int edge_side = 8;    // the side of a node on an open root edge, at least
    int threads = 0;      // as RenderSettings::threads
  };
  FinalGather() = default;
  // Traces every node of `layout` (T-vertices excepted: the interpolant sets
  // them from their edge). `importance` (per element; leaves read) is what
  // decides a node's ray count: where its mean over the pilot's rays has a
  // relative standard error above settings.error the node is traced again
  // with twice the side. Throws Error(cancelled) through `progress`.
  FinalGather(const RadiosityMesh& mesh, const VertexBrightness& layout, const RayScene& rays,
              std::span<const float> importance, const Settings& settings, Progress& progress);

  // One value per node of the layout: own[r] + rho[r] * the mean of `seen`
  // (per element of mesh.hierarchy; leaves read) over the node's rays, r
  // the node's root; 0 for T-vertices.
  std::vector<Rgb> node_values(std::span<const Rgb> seen, std::span<const Rgb> root_rho,
                               std::span<const Rgb> root_own) const;

  std::uint64_t rays() const { return rays_; }
  std::size_t memory_bytes() const;

 private:
  std::vector<std::uint32_t> node_root_;  // per node
  std::vector<std::uint32_t> first_;      // per node, its first entry (node count + 1)
  std::vector<std::uint32_t> leaf_;       // per entry, the element hit
  std::vector<float> weight_;             // per entry, the share of the node's rays
  std::uint64_t rays_ = 0;
};

}  // namespace illum
