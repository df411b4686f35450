#pragma once
// Step 3 of the seed's radiosity: solve (I - M) B = E, M_ij = rho_i F_ij, per
// channel, on a hierarchy of elements linked at adaptive levels (hierarchical
// radiosity, Hanrahan, Salzman & Aupperle 1991). A flat system (the
// textbook's n patches, every pair linked) is the special case of roots
// without children.
//
// The hierarchy is a forest. Receivers are patch trees: a patch element
// gathers over its links, pushes what it gathered down to its children (the
// same brightness per unit area) and pulls their brightness back up as an
// area-weighted average. Clusters (groups of patch trees) only send: their
// brightness is the area-weighted average of their children's.
#include <cstdint>
#include <span>
#include <vector>

#include "core/scene/scene.h"
#include "core/util/parallel.h"

namespace illum {

// The geometry-only part of a linked hierarchy: what stays valid when
// materials or lights change.
struct RadiosityHierarchy {
  static constexpr std::uint32_t kNone = 0xffffffffu;

  // Per element. Children of e are first_child[e] .. first_child[e] +
  // child_count[e] - 1; a leaf has child_count 0.
  std::vector<std::uint32_t> parent;  // kNone for a top-level element
  std::vector<std::uint32_t> first_child;
  std::vector<std::uint8_t> child_count;
  std::vector<float> area;  // world units^2, > 0
  std::vector<std::uint8_t> is_cluster;

  // Receivers in Gauss–Seidel order: the roots of the patch trees (every
  // patch element descends from exactly one of them).
  std::vector<std::uint32_t> receivers;

  // Links by receiver (compressed rows): element e gathers
  // sum over k in [link_begin[e], link_begin[e + 1]) of
  // link_factor[k] * B[link_source[k]]. link_begin has one entry per element
  // plus one. A factor is F_ij times the visible fraction.
  std::vector<std::uint32_t> link_begin;
  std::vector<std::uint32_t> link_source;
  std::vector<float> link_factor;

  // Per element, read at leaves (empty: all 1): the factor by which a leaf
  // scales what its ancestors gathered before adding its own links'. A leaf
  // takes its ancestors' links with their average factors over the larger
  // ancestor; the scale is the ratio of the factors its own area has to
  // those links' sources to those averages, so that its row sum is what its
  // own geometry gives (a closed scene's is 1) rather than its ancestor's.
  std::vector<float> push_scale;
  // Per element (empty: the area): its weight in its parent's brightness.
  // Below the base patches the area; a base patch's area times how open it
  // is (a patch that exchanges light with little of the scene, such as
  // floor under a box, counts less in its clusters' brightness, which
  // stands for what a far receiver sees); a cluster's the sum of its
  // children's.
  std::vector<float> pull_weight;

  std::size_t element_count() const { return area.size(); }
  std::size_t link_count() const { return link_source.size(); }
  std::size_t memory_bytes() const;
};

struct SolverSettings {
  // Stop when ||r||_inf / (1 - ||M||_inf) < tolerance: a bound on the largest
  // error of any leaf's brightness (brightness units, as the emission).
  double tolerance = 1e-3;
  int max_iterations = 1000;
  int threads = 0;  // for the residual, which is evaluated in parallel (0 = all cores)
};

struct SolveReport {
  int iterations = 0;        // Gauss–Seidel sweeps done
  double residual = 0.0;     // ||E + M B - B||_inf over leaves and channels after the last sweep
  double m_norm = 0.0;       // ||M||_inf = max over leaves of rho_i * sum_j F_ij
  double rho_max = 0.0;      // the largest reflectance of a leaf (any channel)
  // The largest row sum sum_j F_ij of a leaf (its links' factors and its
  // ancestors', scaled by its push_scale). Exact factors give at most 1, a
  // closed scene's exactly 1; quadrature, visibility sampling and the
  // clusters' point-source kernel leave them a little off.
  double max_row_sum = 0.0;
  double min_row_sum = 0.0;  // the smallest (a closed scene's are all 1)
  // residual / (1 - m_norm): a bound on the largest error of any leaf's
  // brightness against the exact solution of the linked system, whatever
  // the row sums (a contraction's a-posteriori bound); +inf when m_norm >= 1.
  double error_bound = 0.0;
  // error_bound < tolerance. Where m_norm >= 1 (a few leaves whose row sums
  // exceed 1 / rho) no such bound exists, and the solve is judged by its
  // residual alone (residual < tolerance, the usual stopping rule), with
  // error_bound left at +inf so that nobody reads it as a bound.
  bool converged = false;
};

// Solves for the brightness B of every element (leaves: B = E + rho (H +
// gathered); inner elements: area-weighted averages). `reflectance`,
// `emission` and `irradiance` are per element and read at leaves only;
// `irradiance` is the light arriving directly from the scene's lamps, per unit
// area. `brightness` is the starting guess when it has one entry per element
// (a previous solution speeds up a re-solve), otherwise it is reset to E.
// `unlinked` (per element, read at leaves; empty: none) is emission the
// links do not carry, because `irradiance` already holds the light it sends
// directly (emitting patches gathered per point, as area lights: the links
// then carry B - unlinked). Throws Error(cancelled) through `progress`.
SolveReport solve_radiosity(const RadiosityHierarchy& hierarchy, std::span<const Rgb> reflectance,
                            std::span<const Rgb> emission, std::span<const Rgb> irradiance,
                            const SolverSettings& settings, std::vector<Rgb>& brightness,
                            Progress& progress, std::span<const Rgb> unlinked = {});

}  // namespace illum
