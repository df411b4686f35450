// The solver against exact answers (issue 5, "Must show"): the six-patch
// cube, the furnace test, energy balance, and hierarchies that must give the
// flat system's answer.
#include "core/radiosity/radiosity_solver.h"

#include <vector>

#include <gtest/gtest.h>

#include "core/radiosity/form_factor.h"
#include "core/util/error.h"

namespace illum {
namespace {

using Poly = std::vector<glm::dvec3>;

// The unit cube's faces, each counter-clockwise seen from inside: floor,
// ceiling, then the four walls.
std::vector<Poly> cube_faces() {
  return {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}},
          {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}}, {{0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}},
          {{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}}, {{1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0}}};
}

// The four quarters of a quad, each with the quad's orientation.
std::vector<Poly> quarters(const Poly& q) {
  auto at = [&](double u, double v) {
    return (1 - u) * (1 - v) * q[0] + u * (1 - v) * q[1] + u * v * q[2] + (1 - u) * v * q[3];
  };
  std::vector<Poly> out;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const double u0 = 0.5 * i, v0 = 0.5 * j;
      out.push_back({at(u0, v0), at(u0 + 0.5, v0), at(u0 + 0.5, v0 + 0.5), at(u0, v0 + 0.5)});
    }
  return out;
}

// Builds a flat system (no children, no clusters) linking every pair of
// patches with its exact unoccluded factor (a convex room: all visible).
RadiosityHierarchy flat_system(const std::vector<Poly>& patches) {
  RadiosityHierarchy h;
  const std::uint32_t n = static_cast<std::uint32_t>(patches.size());
  h.parent.assign(n, RadiosityHierarchy::kNone);
  h.first_child.assign(n, 0);
  h.child_count.assign(n, 0);
  h.is_cluster.assign(n, 0);
  for (const Poly& p : patches) h.area.push_back(static_cast<float>(polygon_area(p)));
  h.link_begin.push_back(0);
  for (std::uint32_t i = 0; i < n; ++i) {
    h.receivers.push_back(i);
    for (std::uint32_t j = 0; j < n; ++j) {
      if (i == j) continue;
      const double f = polygon_form_factor(patches[i], patches[j], 16);
      if (f <= 0.0) continue;
      h.link_source.push_back(j);
      h.link_factor.push_back(static_cast<float>(f));
    }
    h.link_begin.push_back(static_cast<std::uint32_t>(h.link_source.size()));
  }
  return h;
}

SolverSettings tight() {
  SolverSettings s;
  s.tolerance = 1e-7;
  s.max_iterations = 10000;
  return s;
}

TEST(RadiositySolver, SixPatchCubeWithAnEmittingFloor) {
  // Floor E = 1, rho = 0.5 everywhere. By symmetry B_f, B_c, B_w solve
  //   B_f = 1 + (p B_c + 4 q B_w)/2, B_c = (p B_f + 4 q B_w)/2,
  //   B_w = (q B_f + q B_c + (p + 2q) B_w)/2
  // with p = 0.1998249, q = 0.2000438: 1.0909091, 0.1817458, 0.1818363.
  const RadiosityHierarchy h = flat_system(cube_faces());
  std::vector<Rgb> rho(6, Rgb(0.5f)), e(6, Rgb(0.0f)), none(6, Rgb(0.0f)), b;
  e[0] = Rgb(1.0f);
  Progress progress;
  const SolveReport report = solve_radiosity(h, rho, e, none, tight(), b, progress);
  EXPECT_TRUE(report.converged);
  EXPECT_LT(report.error_bound, 1e-7);
  EXPECT_NEAR(report.m_norm, 0.5, 1e-6);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(b[0][c], 1.0909091, 2e-6);
    EXPECT_NEAR(b[1][c], 0.1817458, 2e-6);
    for (int w = 2; w < 6; ++w) EXPECT_NEAR(b[w][c], 0.1818363, 2e-6);
  }
}

TEST(RadiositySolver, FurnaceClosedBoxGivesEOverOneMinusRho) {
  // Every patch of a closed box emitting E with reflectance rho: B = E + rho
  // B (the whole hemisphere is box), B = E / (1 - rho). The box is the cube
  // with each face in quarters, so the factors are unequal.
  std::vector<Poly> patches;
  for (const Poly& f : cube_faces())
    for (const Poly& q : quarters(f)) patches.push_back(q);
  const RadiosityHierarchy h = flat_system(patches);
  for (float r : {0.5f, 0.9f}) {
    const Rgb e(0.3f, 1.0f, 2.0f);
    std::vector<Rgb> rho(patches.size(), Rgb(r)), em(patches.size(), e), none(patches.size(), Rgb(0.0f)), b;
    Progress progress;
    const SolveReport report = solve_radiosity(h, rho, em, none, tight(), b, progress);
    EXPECT_TRUE(report.converged) << "rho " << r;
    for (const Rgb& v : b)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(v[c], e[c] / (1.0f - r), 2e-5 * e[c] / (1.0f - r)) << "rho " << r;
  }
}

TEST(RadiositySolver, EnergyBalanceOfAClosedScene) {
  // Absorbed = emitted: sum A_i (1 - rho_i)(B_i - E_i)/rho_i = sum A_i E_i,
  // since B_i - E_i = rho_i B_in_i and all light stays in the box.
  std::vector<Poly> patches;
  for (const Poly& f : cube_faces())
    for (const Poly& q : quarters(f)) patches.push_back(q);
  const RadiosityHierarchy h = flat_system(patches);
  const std::size_t n = patches.size();
  std::vector<Rgb> rho(n), em(n, Rgb(0.0f)), none(n, Rgb(0.0f)), b;
  for (std::size_t i = 0; i < n; ++i) rho[i] = Rgb(0.2f + 0.03f * (i % 7), 0.6f, 0.85f - 0.02f * (i % 5));
  em[1] = Rgb(5.0f, 2.0f, 1.0f);
  em[13] = Rgb(0.0f, 3.0f, 0.5f);
  Progress progress;
  solve_radiosity(h, rho, em, none, tight(), b, progress);
  for (int c = 0; c < 3; ++c) {
    double absorbed = 0.0, emitted = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      absorbed += h.area[i] * (1.0 - rho[i][c]) * (b[i][c] - em[i][c]) / rho[i][c];
      emitted += h.area[i] * em[i][c];
    }
    EXPECT_NEAR(absorbed, emitted, 1e-5 * emitted) << "channel " << c;
  }
}

TEST(RadiositySolver, LampIrradianceIsReflected) {
  // One patch, no links: B = E + rho H.
  RadiosityHierarchy h;
  h.parent = {RadiosityHierarchy::kNone};
  h.first_child = {0};
  h.child_count = {0};
  h.is_cluster = {0};
  h.area = {2.0f};
  h.receivers = {0};
  h.link_begin = {0, 0};
  std::vector<Rgb> rho{Rgb(0.5f, 0.25f, 1.0f)}, e{Rgb(0.1f)}, hl{Rgb(2.0f)}, b;
  Progress progress;
  const SolveReport report = solve_radiosity(h, rho, e, hl, tight(), b, progress);
  EXPECT_TRUE(report.converged);
  EXPECT_FLOAT_EQ(b[0].x, 1.1f);
  EXPECT_FLOAT_EQ(b[0].y, 0.6f);
  EXPECT_FLOAT_EQ(b[0].z, 2.1f);
}

// The cube's six faces as roots, each split into four leaves; the floor's
// leaves gather from the ceiling's leaves one by one and from the walls as
// wholes; every other face gathers from whole faces at the top. Optionally
// the four walls are grouped under one cluster that the floor's leaves link
// to instead.
struct MixedCube {
  RadiosityHierarchy h;
  std::vector<Poly> polys;  // per element (clusters: empty)
};

MixedCube mixed_cube(bool cluster_walls) {
  MixedCube m;
  RadiosityHierarchy& h = m.h;
  const std::vector<Poly> faces = cube_faces();
  auto add = [&](const Poly& p, std::uint32_t parent) {
    h.parent.push_back(parent);
    h.first_child.push_back(0);
    h.child_count.push_back(0);
    h.is_cluster.push_back(0);
    h.area.push_back(static_cast<float>(polygon_area(p)));
    m.polys.push_back(p);
    return static_cast<std::uint32_t>(h.area.size() - 1);
  };
  for (std::uint32_t f = 0; f < 6; ++f) add(faces[f], RadiosityHierarchy::kNone);  // 0..5
  for (std::uint32_t f = 0; f < 6; ++f) {
    h.first_child[f] = static_cast<std::uint32_t>(h.area.size());
    h.child_count[f] = 4;
    for (const Poly& q : quarters(faces[f])) add(q, f);  // 6 + 4f + k
    h.receivers.push_back(f);
  }
  std::uint32_t cluster = RadiosityHierarchy::kNone;
  if (cluster_walls) {
    // The cluster's children must be contiguous: walls 2..5.
    cluster = static_cast<std::uint32_t>(h.area.size());
    h.parent.push_back(RadiosityHierarchy::kNone);
    h.first_child.push_back(2);
    h.child_count.push_back(4);
    h.is_cluster.push_back(1);
    h.area.push_back(h.area[2] + h.area[3] + h.area[4] + h.area[5]);
    m.polys.push_back({});
    for (std::uint32_t w = 2; w < 6; ++w) h.parent[w] = cluster;
  }
  std::vector<std::vector<std::pair<std::uint32_t, float>>> links(h.area.size());
  auto ff = [&](std::uint32_t i, std::uint32_t j) {
    return static_cast<float>(polygon_form_factor(m.polys[i], m.polys[j], 16));
  };
  for (std::uint32_t k = 0; k < 4; ++k) {
    const std::uint32_t leaf = 6 + k;  // the floor's leaves
    for (std::uint32_t c = 0; c < 4; ++c) links[leaf].push_back({6 + 4 + c, ff(leaf, 6 + 4 + c)});
    if (cluster_walls) {
      float sum = 0.0f;
      for (std::uint32_t w = 2; w < 6; ++w) sum += ff(leaf, w);
      links[leaf].push_back({cluster, sum});
    } else {
      for (std::uint32_t w = 2; w < 6; ++w) links[leaf].push_back({w, ff(leaf, w)});
    }
  }
  for (std::uint32_t f = 1; f < 6; ++f)
    for (std::uint32_t g = 0; g < 6; ++g)
      if (g != f) {
        const float v = ff(f, g);
        if (v > 0.0f) links[f].push_back({g, v});
      }
  h.link_begin.push_back(0);
  for (const auto& row : links) {
    for (const auto& [s, v] : row) {
      h.link_source.push_back(s);
      h.link_factor.push_back(v);
    }
    h.link_begin.push_back(static_cast<std::uint32_t>(h.link_source.size()));
  }
  return m;
}

TEST(RadiositySolver, HierarchicalFurnaceWithLinksAtMixedLevels) {
  for (bool cluster : {false, true}) {
    const MixedCube m = mixed_cube(cluster);
    const std::size_t n = m.h.element_count();
    for (float r : {0.5f, 0.9f}) {
      std::vector<Rgb> rho(n, Rgb(r)), em(n, Rgb(1.0f)), none(n, Rgb(0.0f)), b;
      Progress progress;
      const SolveReport report = solve_radiosity(m.h, rho, em, none, tight(), b, progress);
      EXPECT_TRUE(report.converged);
      for (std::size_t e = 0; e < n; ++e) EXPECT_NEAR(b[e].x, 1.0f / (1.0f - r), 2e-5f / (1.0f - r)) << e;
    }
  }
}

TEST(RadiositySolver, HierarchyPushesGatheredLightToItsLeaves) {
  // Floor E = 1 as in the six-patch cube, emission and reflectance held by
  // the leaves. With links between whole faces the leaves of a face all get
  // the face's six-patch answer; the ceiling's leaves are linked one by one
  // and must average to it.
  const MixedCube m = mixed_cube(false);
  const std::size_t n = m.h.element_count();
  std::vector<Rgb> rho(n, Rgb(0.5f)), em(n, Rgb(0.0f)), none(n, Rgb(0.0f)), b;
  for (std::uint32_t k = 0; k < 4; ++k) em[6 + k] = Rgb(1.0f);
  Progress progress;
  solve_radiosity(m.h, rho, em, none, tight(), b, progress);
  // The floor leaves gather exactly (the walls and ceiling are each uniform
  // to within what they gather from the floor as a whole), so the face
  // averages match the flat six-patch solution closely.
  EXPECT_NEAR(b[0].x, 1.0909091f, 2e-4f);
  EXPECT_NEAR(b[1].x, 0.1817458f, 2e-4f);
  for (std::uint32_t w = 2; w < 6; ++w) EXPECT_NEAR(b[w].x, 0.1818363f, 2e-4f);
  // A parent is the area-weighted mean of its leaves.
  for (std::uint32_t f = 0; f < 6; ++f) {
    const float mean = 0.25f * (b[6 + 4 * f].x + b[7 + 4 * f].x + b[8 + 4 * f].x + b[9 + 4 * f].x);
    EXPECT_NEAR(b[f].x, mean, 1e-6f);
  }
}

TEST(RadiositySolver, StopsAtTheIterationLimitAndSaysSo) {
  const RadiosityHierarchy h = flat_system(cube_faces());
  std::vector<Rgb> rho(6, Rgb(0.9f)), e(6, Rgb(1.0f)), none(6, Rgb(0.0f)), b;
  SolverSettings s;
  s.tolerance = 1e-9;
  s.max_iterations = 3;
  Progress progress;
  const SolveReport report = solve_radiosity(h, rho, e, none, s, b, progress);
  EXPECT_FALSE(report.converged);
  EXPECT_EQ(report.iterations, 3);
  EXPECT_GT(report.error_bound, 1e-9);
}

TEST(RadiositySolver, Cancels) {
  const RadiosityHierarchy h = flat_system(cube_faces());
  std::vector<Rgb> rho(6, Rgb(0.9f)), e(6, Rgb(1.0f)), none(6, Rgb(0.0f)), b;
  std::atomic<int> flag{1};
  Progress progress({}, &flag);
  EXPECT_THROW(solve_radiosity(h, rho, e, none, tight(), b, progress), Error);
}

}  // namespace
}  // namespace illum
