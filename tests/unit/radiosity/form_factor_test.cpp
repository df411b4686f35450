// Form factors against closed-form answers (issue 5, "Must show").
#include "core/radiosity/form_factor.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "core/radiosity/gauss_legendre.h"

namespace illum {
namespace {

using Poly = std::vector<glm::dvec3>;

// Parallel unit squares one above the other at distance h (Siegel & Howell's
// table of configuration factors, directly opposed parallel rectangles):
// X = Y = 1/h, F = 2/(pi X Y) [ ln sqrt((1+X^2)(1+Y^2)/(1+X^2+Y^2))
//   + X sqrt(1+Y^2) atan(X/sqrt(1+Y^2)) + Y sqrt(1+X^2) atan(Y/sqrt(1+X^2))
//   - X atan X - Y atan Y ].
double parallel_rectangles(double x, double y) {
  const double a = std::log(std::sqrt((1 + x * x) * (1 + y * y) / (1 + x * x + y * y)));
  const double b = x * std::sqrt(1 + y * y) * std::atan(x / std::sqrt(1 + y * y));
  const double c = y * std::sqrt(1 + x * x) * std::atan(y / std::sqrt(1 + x * x));
  return 2.0 / (std::numbers::pi * x * y) * (a + b + c - x * std::atan(x) - y * std::atan(y));
}

// Perpendicular rectangles sharing an edge (Siegel & Howell), common edge of
// length l, the receiver of width w, the source of height h; H = h/l, W = w/l:
// F = 1/(pi W) [ W atan(1/W) + H atan(1/H) - sqrt(H^2+W^2) atan(1/sqrt(H^2+W^2))
//   + 1/4 ln( (1+W^2)(1+H^2)/(1+W^2+H^2) * (W^2 (1+W^2+H^2)/((1+W^2)(W^2+H^2)))^(W^2)
//             * (H^2 (1+H^2+W^2)/((1+H^2)(H^2+W^2)))^(H^2) ) ].
double perpendicular_rectangles(double h, double w) {
  const double h2 = h * h, w2 = w * w, s = std::sqrt(h2 + w2);
  const double t = w * std::atan(1 / w) + h * std::atan(1 / h) - s * std::atan(1 / s);
  const double l = std::log((1 + w2) * (1 + h2) / (1 + w2 + h2)) +
                   w2 * std::log(w2 * (1 + w2 + h2) / ((1 + w2) * (w2 + h2))) +
                   h2 * std::log(h2 * (1 + h2 + w2) / ((1 + h2) * (h2 + w2)));
  return (t + 0.25 * l) / (std::numbers::pi * w);
}

// The floor z = 0 of the unit cube, facing up (+z), and the other faces
// facing inwards, each counter-clockwise seen from inside.
Poly floor_face() { return {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}; }
Poly ceiling_face() { return {{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}}; }
Poly wall_y0() { return {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}}; }
Poly wall_y1() { return {{0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}}; }
Poly wall_x0() { return {{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}}; }
Poly wall_x1() { return {{1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0}}; }

TEST(GaussLegendre, IntegratesPolynomialsOfDegreeTwoNMinusOneExactly) {
  for (int n = 1; n <= kMaxGaussLegendreOrder; ++n) {
    const GaussLegendreRule rule = gauss_legendre(n);
    for (int degree = 0; degree <= 2 * n - 1; ++degree) {
      double sum = 0.0;
      for (int i = 0; i < n; ++i) sum += rule.weights[i] * std::pow(rule.nodes[i], degree);
      EXPECT_NEAR(sum, 1.0 / (degree + 1), 1e-13) << "n=" << n << " degree=" << degree;
    }
  }
}

TEST(GaussLegendre, RejectsOrdersOutsideTheTable) {
  EXPECT_THROW(gauss_legendre(0), std::exception);
  EXPECT_THROW(gauss_legendre(kMaxGaussLegendreOrder + 1), std::exception);
}

TEST(FormFactor, ClosedFormReferencesMatchThePublishedValues) {
  // The numbers, to check the formulas above before using them.
  EXPECT_NEAR(parallel_rectangles(1, 1), 0.1998249, 5e-8);
  EXPECT_NEAR(perpendicular_rectangles(1, 1), 0.2000438, 5e-8);
}

TEST(FormFactor, ParallelUnitSquaresAtDistanceOne) {
  const Poly receiver = floor_face();
  const Poly source = ceiling_face();
  EXPECT_NEAR(polygon_form_factor(receiver, source, 8), 0.1998249, 5e-7);
}

TEST(FormFactor, PerpendicularUnitSquaresSharingAnEdge) {
  // The integrand has a log singularity in its derivative along the shared
  // edge; the exact inner integral keeps the outer one well behaved.
  EXPECT_NEAR(polygon_form_factor(floor_face(), wall_y0(), 16), 0.2000438, 5e-7);
}

TEST(FormFactor, PerpendicularRectanglesOfUnequalSize) {
  // Receiver 1 (edge) x 2 (width), source 1 x 0.5 (height): H = 0.5, W = 2.
  const Poly receiver = {{0, 0, 0}, {1, 0, 0}, {1, 2, 0}, {0, 2, 0}};
  const Poly source = {{0, 0, 0}, {0, 0, 0.5}, {1, 0, 0.5}, {1, 0, 0}};
  // The receiver reaches four source heights away from the shared edge, where
  // the integrand's x log x behaviour converges slowly: the top order needed.
  EXPECT_NEAR(polygon_form_factor(receiver, source, kMaxGaussLegendreOrder), perpendicular_rectangles(0.5, 2.0),
              5e-7);
}

TEST(FormFactor, DifferentialElementUnderACoaxialDiskOfRadiusEqualToHeight) {
  // F = R^2 / (h^2 + R^2) = 1/2 for R = h; the disk as a regular 8-gon would
  // be too coarse, so take a 4096-gon, whose factor is below 1/2 by about
  // (pi/N)^2 / 2 ~ 3e-7 (the inscribed polygon's share of the disk's area).
  const int sides = 4096;
  Poly disk;
  for (int k = 0; k < sides; ++k) {
    // Counter-clockwise seen from below (the front faces the element).
    const double a = -2.0 * std::numbers::pi * k / sides;
    disk.push_back({std::cos(a), std::sin(a), 1.0});
  }
  // point_polygon_form_factor takes at most 8 vertices: split into a fan of
  // triangles, which sum because the factor is additive over the source.
  double f = 0.0;
  for (int k = 0; k < sides; ++k) {
    const Poly tri = {{0, 0, 1}, disk[k], disk[(k + 1) % sides]};
    f += point_polygon_form_factor({0, 0, 0}, {0, 0, 1}, tri);
  }
  EXPECT_NEAR(f, 0.5, 1e-6);
}

TEST(FormFactor, ClosureOfACube) {
  // From each face the other five together take all the light.
  const std::vector<Poly> faces = {floor_face(), ceiling_face(), wall_y0(), wall_y1(), wall_x0(), wall_x1()};
  for (std::size_t i = 0; i < faces.size(); ++i) {
    double sum = 0.0;
    for (std::size_t j = 0; j < faces.size(); ++j)
      if (j != i) sum += polygon_form_factor(faces[i], faces[j], 16);
    EXPECT_NEAR(sum, 1.0, 1e-6) << "face " << i;
  }
}

TEST(FormFactor, PointInsideACubeSeesAllOfItsHemisphere) {
  // Any differential element inside a closed box: its factors to all faces
  // sum to 1 (the clipped contour integrals cover the hemisphere).
  const std::vector<Poly> faces = {floor_face(), ceiling_face(), wall_y0(), wall_y1(), wall_x0(), wall_x1()};
  const glm::dvec3 p(0.3, 0.6, 0.2);
  const glm::dvec3 normals[] = {glm::normalize(glm::dvec3(1, 2, 3)), {0, 0, -1}, glm::normalize(glm::dvec3(-1, 0.2, 0))};
  for (const glm::dvec3& n : normals) {
    double sum = 0.0;
    for (const Poly& face : faces) sum += point_polygon_form_factor(p, n, face);
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
}

TEST(FormFactor, Reciprocity) {
  // A_i F_ij = A_j F_ji for unequal, tilted patches (a quad and a triangle).
  const Poly quad = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0.2}, {0, 1, 0.2}};
  const Poly tri = {{0.5, 0.3, 1.5}, {0.2, 1.4, 1.1}, {1.7, 0.9, 1.3}};
  const double aij = polygon_area(quad) * polygon_form_factor(quad, tri, 12);
  const double aji = polygon_area(tri) * polygon_form_factor(tri, quad, 12);
  EXPECT_GT(aij, 0.01);
  EXPECT_NEAR(aij, aji, 1e-6 * aij);
}

// The textbook evaluation of Lambert's sum, every edge's angle from libm's
// atan2 and the polygon clipped as Baum et al. do: an independent reference
// for point_polygon_form_factor's own arctangent and its unclipped fast path.
double libm_point_polygon_form_factor(const glm::dvec3& p, const glm::dvec3& n, const Poly& polygon) {
  if (glm::dot(p - polygon[0], polygon_normal(polygon)) <= 0.0) return 0.0;
  Poly r;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const glm::dvec3 a = polygon[k] - p, b = polygon[(k + 1) % polygon.size()] - p;
    const double da = glm::dot(n, a), db = glm::dot(n, b);
    if (da >= 0.0) r.push_back(a);
    if ((da >= 0.0) != (db >= 0.0)) r.push_back(a + da / (da - db) * (b - a));
  }
  if (r.size() < 3) return 0.0;
  double sum = 0.0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    const glm::dvec3 c = glm::cross(r[(k + 1) % r.size()], r[k]);
    const double len = glm::length(c);
    if (len > 0.0) sum += std::atan2(len, glm::dot(r[k], r[(k + 1) % r.size()])) * glm::dot(n, c) / len;
  }
  return std::max(0.0, sum / (2.0 * std::numbers::pi));
}

TEST(FormFactor, PointToPolygonAgreesWithTheLibmEvaluation) {
  // Random points, normals and polygons (quads and triangles, near and far,
  // cut by the tangent plane or not): the same factor to 1e-14 of the
  // point's whole hemisphere, whatever edge angles from 0 to pi occur.
  std::uint64_t state = 12345;
  const auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  const auto point = [&](double scale) { return scale * glm::dvec3(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5); };
  int cut = 0, whole = 0;
  for (int i = 0; i < 20000; ++i) {
    const double scale = i % 3 == 0 ? 0.1 : i % 3 == 1 ? 1.0 : 10.0;
    const glm::dvec3 centre = point(4.0), u = point(scale), v = point(scale);
    Poly poly = {centre, centre + u, centre + u + v};
    if (i % 2 == 0) poly.push_back(centre + v);
    const glm::dvec3 p = point(2.0);
    const glm::dvec3 n = glm::normalize(point(1.0) + glm::dvec3(1e-3));
    const double want = libm_point_polygon_form_factor(p, n, poly);
    EXPECT_NEAR(point_polygon_form_factor(p, n, poly), want, 1e-14) << "case " << i;
    bool all = true, any = false;
    for (const glm::dvec3& q : poly) {
      all &= glm::dot(n, q - p) >= 0.0;
      any |= glm::dot(n, q - p) >= 0.0;
    }
    if (want > 0.0) (all ? whole : cut) += any ? 1 : 0;
  }
  EXPECT_GT(cut, 1000);  // both paths were taken
  EXPECT_GT(whole, 1000);
}

TEST(FormFactor, FacingAwayOrBehindIsZero) {
  // The source's back faces the receiver.
  Poly back = ceiling_face();
  std::swap(back[1], back[3]);
  EXPECT_EQ(polygon_form_factor(floor_face(), back, 4), 0.0);
  // Coplanar patches exchange nothing.
  const Poly next = {{1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}};
  EXPECT_EQ(polygon_form_factor(floor_face(), next, 4), 0.0);
}

TEST(FormFactor, QuadratureWeightsSumToTheArea) {
  const Poly tri = {{0.5, 0.3, 1.5}, {0.2, 1.4, 1.1}, {1.7, 0.9, 1.3}};
  const Poly quad = {{0, 0, 0}, {3, 0, 0}, {2, 1, 0}, {0, 1.5, 0}};
  for (const Poly* p : {&tri, &quad}) {
    double sum = 0.0;
    for_each_quadrature_point(*p, 5, [&](const glm::dvec3&, double w) { sum += w; });
    EXPECT_NEAR(sum, polygon_area(*p), 1e-12);
  }
}

}  // namespace
}  // namespace illum
