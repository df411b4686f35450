#include "core/radiosity/radiosity_solver.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "core/util/progress_stages.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"

namespace illum {

std::size_t RadiosityHierarchy::memory_bytes() const {
  return parent.capacity() * sizeof(std::uint32_t) + first_child.capacity() * sizeof(std::uint32_t) +
         child_count.capacity() + area.capacity() * sizeof(float) + is_cluster.capacity() +
         receivers.capacity() * sizeof(std::uint32_t) + link_begin.capacity() * sizeof(std::uint32_t) +
         link_source.capacity() * sizeof(std::uint32_t) + link_factor.capacity() * sizeof(float) +
         push_scale.capacity() * sizeof(float);
}

namespace {

float pull_weight(const RadiosityHierarchy& h, std::uint32_t e) {
  return h.pull_weight.empty() ? h.area[e] : h.pull_weight[e];
}

// An inner element's brightness: its children's mean, weighted by
// pull_weight (the area, unless patches hidden from everything count less).
Rgb children_mean(const RadiosityHierarchy& h, const std::vector<Rgb>& b, std::uint32_t e) {
  const std::uint32_t first = h.first_child[e], end = first + h.child_count[e];
  const bool weighted = pull_weight(h, e) > 0.0f;
  Rgb sum(0.0f);
  for (std::uint32_t c = first; c < end; ++c) sum += (weighted ? pull_weight(h, c) : h.area[c]) * b[c];
  return sum / (weighted ? pull_weight(h, e) : h.area[e]);
}

// Four floats in one SSE register (a GCC / Clang vector extension).
using FloatQuad = float __attribute__((vector_size(16)));

// An element's brightness padded to four lanes.
struct WideRgb {
  FloatQuad v;  // w is 0
};

WideRgb widen(const Rgb& v) { return {FloatQuad{v.x, v.y, v.z, 0.0f}}; }

struct Solver {
  const RadiosityHierarchy& h;
  std::span<const Rgb> rho, emission, irradiance;
  std::vector<Rgb>& b;
  // b padded, kept equal to it by set(): the gather, nearly all of a
  // sweep's work, then multiplies and adds the three channels in one
  // instruction per link. The sums are float, in link order (the same bits
  // for any thread count): summing in double and widening each factor and
  // source, as before, took 8 % longer per re-solve for differences of
  // rounding size (about 1e-7 relative), far under any solver tolerance.
  std::vector<WideRgb> wide;
  // What the links do not carry of each element's brightness, pulled like
  // it (empty: nothing): wide holds b - unlinked.
  std::vector<Rgb> unlinked;
  float change = 0.0f;  // largest |B_new - B_old| of a leaf in the current sweep
  // The position in receivers of the tree that holds that leaf: where the
  // next measure looks first (kNoTree: no sweep yet).
  static constexpr std::size_t kNoTree = std::numeric_limits<std::size_t>::max();
  std::size_t changed_most = kNoTree;

  void set(std::uint32_t e, const Rgb& v) {
    b[e] = v;
    wide[e] = widen(unlinked.empty() ? v : v - unlinked[e]);
  }

  Rgb gathered(std::uint32_t e) const {
    FloatQuad sum{0.0f, 0.0f, 0.0f, 0.0f};
    for (std::uint32_t k = h.link_begin[e]; k < h.link_begin[e + 1]; ++k)
      sum += h.link_factor[k] * wide[h.link_source[k]].v;
    return Rgb(sum[0], sum[1], sum[2]);
  }

  float scale(std::uint32_t e) const { return h.push_scale.empty() ? 1.0f : h.push_scale[e]; }

  // What e gathers in all: its own links and, scaled at leaves, `down`.
  Rgb total(std::uint32_t e, const Rgb& down) const {
    return (h.child_count[e] == 0 ? scale(e) * down : down) + gathered(e);
  }

  // Gather at e, push `down` (what e's ancestors gathered) to the leaves and
  // pull their new brightness back up; writes B of the whole subtree.
  Rgb update(std::uint32_t e, const Rgb& down) {
    const Rgb total = this->total(e, down);
    const std::uint32_t n = h.child_count[e];
    if (n == 0) {
      const Rgb next = emission[e] + rho[e] * (irradiance[e] + total);
      const Rgb d = glm::abs(next - b[e]);
      change = std::max({change, d.x, d.y, d.z});
      set(e, next);
      return next;
    }
    Rgb sum(0.0f);
    for (std::uint32_t c = h.first_child[e]; c < h.first_child[e] + n; ++c) sum += h.area[c] * update(c, total);
    set(e, sum / h.area[e]);
    return b[e];
  }

  // The same evaluation without writing: the largest |T(B) - B| over e's
  // leaves, where T(B) = E + rho (H + M B) is one Jacobi step.
  float residual(std::uint32_t e, const Rgb& down) const {
    const Rgb total = this->total(e, down);
    const std::uint32_t n = h.child_count[e];
    if (n == 0) {
      const Rgb r = glm::abs(emission[e] + rho[e] * (irradiance[e] + total) - b[e]);
      return std::max({r.x, r.y, r.z});
    }
    float worst = 0.0f;
    for (std::uint32_t c = h.first_child[e]; c < h.first_child[e] + n; ++c)
      worst = std::max(worst, residual(c, total));
    return worst;
  }

  // Row sums: each leaf's factors, its own and its ancestors'. Returns the
  // largest max_channel(rho) * row sum of a leaf, with the largest row sum
  // in `largest`.
  float row_sums(std::uint32_t e, double down, double& largest, double& smallest) const {
    const std::uint32_t n = h.child_count[e];
    double f = n == 0 ? scale(e) * down : down;
    for (std::uint32_t k = h.link_begin[e]; k < h.link_begin[e + 1]; ++k) f += h.link_factor[k];
    if (n == 0) {
      largest = std::max(largest, f);
      smallest = std::min(smallest, f);
      return static_cast<float>(f) * std::max({rho[e].x, rho[e].y, rho[e].z});
    }
    float worst = 0.0f;
    for (std::uint32_t c = h.first_child[e]; c < h.first_child[e] + n; ++c)
      worst = std::max(worst, row_sums(c, f, largest, smallest));
    return worst;
  }

  void pull_ancestors(std::uint32_t e) {
    for (std::uint32_t a = h.parent[e]; a != RadiosityHierarchy::kNone; a = h.parent[a]) set(a, children_mean(h, b, a));
  }
};

// Inner elements' brightness from their leaves, for a fresh start.
Rgb pull_all(const RadiosityHierarchy& h, std::vector<Rgb>& b, std::uint32_t e) {
  const std::uint32_t n = h.child_count[e];
  if (n == 0) return b[e];
  for (std::uint32_t c = h.first_child[e]; c < h.first_child[e] + n; ++c) pull_all(h, b, c);
  b[e] = children_mean(h, b, e);
  return b[e];
}

// The report's row sums, ||M||_inf and rho_max, before the sweeps.
void report_row_sums(const Solver& s, const RadiosityHierarchy& h, std::span<const Rgb> reflectance,
                     SolveReport& report) {
  report.min_row_sum = std::numeric_limits<double>::infinity();
  for (std::uint32_t r : h.receivers)
    report.m_norm = std::max<double>(report.m_norm, s.row_sums(r, 0.0, report.max_row_sum, report.min_row_sum));
  if (h.receivers.empty()) report.min_row_sum = 0.0;
  float rho_max = 0.0f;
  for (std::uint32_t e = 0; e < h.element_count(); ++e)
    if (h.child_count[e] == 0) rho_max = std::max({rho_max, reflectance[e].x, reflectance[e].y, reflectance[e].z});
  report.rho_max = rho_max;
}

// The stopping rule. ||M||_inf over the leaves (inner elements and clusters
// are convex combinations of leaves), so ||B - B*|| <= ||r|| / (1 - ||M||)
// holds whatever the row sums are; rho_max would not bound it where they
// exceed 1. Where ||M|| >= 1 there is no contraction bound: the residual
// itself decides (SolveReport::converged).
struct StoppingRule {
  double contraction;  // 1 - ||M||_inf
  double tolerance;
  double judged(float residual) const {
    return contraction > 0.0 ? static_cast<double>(residual) / contraction : static_cast<double>(residual);
  }
  bool too_large(float residual) const { return judged(residual) >= tolerance; }
};

void record_residual(const StoppingRule& rule, const SolverSettings& settings, float residual, SolveReport& report) {
  report.residual = residual;
  report.error_bound = rule.contraction > 0.0 ? report.residual / rule.contraction
                                              : std::numeric_limits<double>::infinity();
  report.converged = rule.judged(report.residual) < settings.tolerance;
}

// Measures the residual into `report`. `complete`: the whole maximum, for
// the report the solve returns. Otherwise the measure only decides whether
// to go on, and stops at the first receiver tree whose residual rules
// convergence out (a sweep follows, then another measure, so a partial
// maximum is never returned). Either way the decision is the same as a
// complete measure's.
void measure(const Solver& s, const StoppingRule& rule, const SolverSettings& settings, bool complete,
             SolveReport& report, Progress& progress) {
  const RadiosityHierarchy& h = s.h;
  // The tree whose leaf changed most in the last sweep holds the largest
  // residual more often than not (the residual after a sweep is about the
  // next sweep's change): when its residual alone rules convergence out,
  // that is the measure's decision, at the cost of one tree instead of up
  // to all of them (on the Cornell box's kd re-solves that tree alone
  // decided every measure that did not end the solve). The same decision as
  // a full measure's, so the same sweeps and the same result.
  if (!complete && s.changed_most != Solver::kNoTree) {
    const float r = s.residual(h.receivers[s.changed_most], Rgb(0.0f));
    if (rule.too_large(r)) return record_residual(rule, settings, r, report);
  }
  // Progress holds still meanwhile (a zero-width stage at the current point).
  ProgressStages stages(progress);
  const double done = std::min(1.0, static_cast<double>(report.iterations) / settings.max_iterations);
  progress.set_stage(stages.at(done), stages.at(done));
  // In parallel over small chunks of receivers (a receiver tree can hold
  // thousands of links, and the residual is a whole sweep's gathering); the
  // maximum does not depend on the order, so neither does the result.
  const std::size_t chunk = 32;
  std::vector<float> chunk_worst((h.receivers.size() + chunk - 1) / chunk, 0.0f);
  std::atomic<bool> ruled_out{false};
  parallel_for(chunk_worst.size(), settings.threads, progress, [&](std::size_t c) {
    const std::size_t end = std::min(h.receivers.size(), (c + 1) * chunk);
    for (std::size_t i = c * chunk; i < end; ++i) {
      if (!complete && ruled_out.load(std::memory_order_relaxed)) return;
      const float r = s.residual(h.receivers[i], Rgb(0.0f));
      chunk_worst[c] = std::max(chunk_worst[c], r);
      if (!complete && rule.too_large(r)) ruled_out.store(true, std::memory_order_relaxed);
    }
  });
  float worst = 0.0f;
  for (float w : chunk_worst) worst = std::max(worst, w);
  record_residual(rule, settings, worst, report);
}

// One Gauss–Seidel sweep over the receivers' trees: each tree gathers from
// the current brightness of everything, including trees already updated in
// this sweep, and its clusters are brought up to date at once.
void sweep(Solver& s, Progress& progress) {
  s.change = 0.0f;
  for (std::size_t i = 0; i < s.h.receivers.size(); ++i) {
    if ((i & 255) == 0) progress.check_cancelled();
    const std::uint32_t r = s.h.receivers[i];
    const float before = s.change;
    s.update(r, Rgb(0.0f));
    if (s.change > before) s.changed_most = i;
    s.pull_ancestors(r);
  }
}

// Every element's value from its leaves' (top-level elements pull their trees).
void pull_forest(const RadiosityHierarchy& h, std::vector<Rgb>& b) {
  for (std::uint32_t e = 0; e < h.element_count(); ++e)
    if (h.parent[e] == RadiosityHierarchy::kNone) pull_all(h, b, e);
}

}  // namespace

SolveReport solve_radiosity(const RadiosityHierarchy& hierarchy, std::span<const Rgb> reflectance,
                            std::span<const Rgb> emission, std::span<const Rgb> irradiance,
                            const SolverSettings& settings, std::vector<Rgb>& brightness,
                            Progress& progress, std::span<const Rgb> unlinked) {
  const std::size_t n = hierarchy.element_count();
  if (reflectance.size() != n || emission.size() != n || irradiance.size() != n ||
      hierarchy.link_begin.size() != n + 1 || (!unlinked.empty() && unlinked.size() != n))
    throw Error(Status::internal, "solve_radiosity", "per-element arrays disagree in length");
  const bool warm = brightness.size() == n;
  if (!warm) {
    brightness.assign(emission.begin(), emission.end());
    pull_forest(hierarchy, brightness);
  }
  check_memory(n, sizeof(WideRgb) + (unlinked.empty() ? 0 : sizeof(Rgb)), "radiosity", "the solver's brightness");
  Solver s{hierarchy, reflectance, emission, irradiance, brightness, std::vector<WideRgb>(n), {}};
  if (!unlinked.empty()) {
    s.unlinked.assign(unlinked.begin(), unlinked.end());
    pull_forest(hierarchy, s.unlinked);
  }
  for (std::uint32_t e = 0; e < n; ++e) s.set(e, brightness[e]);
  SolveReport report;
  report_row_sums(s, hierarchy, reflectance, report);
  const StoppingRule rule{1.0 - report.m_norm, settings.tolerance};
  // Only a measure that finds the solve converged (which scans everything
  // anyway) or follows the last sweep allowed can end it; the others may
  // stop early.
  if (warm) measure(s, rule, settings, settings.max_iterations < 1, report, progress);
  // The residual costs a sweep's work, so it is measured only once a sweep
  // changes no leaf by more than the tolerance allows (the residual after a
  // sweep is about the next sweep's change).
  while (!report.converged && report.iterations < settings.max_iterations) {
    sweep(s, progress);
    ++report.iterations;
    if (s.change < 2.0 * settings.tolerance || report.iterations == settings.max_iterations)
      measure(s, rule, settings, report.iterations == settings.max_iterations, report, progress);
    progress.report(std::min(1.0, static_cast<double>(report.iterations) / settings.max_iterations));
  }
  return report;
}

}  // namespace illum
