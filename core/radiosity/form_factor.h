#pragma once
// Form factors between flat patches (issue 5, step 2; the seed's "Radiosity",
// step 2):
//   F_ij = (1/A_i) \int_{A_i} \int_{A_j} cos(phi_i) cos(phi_j) / (pi r^2) dA_j dA_i.
// The inner integral, from a point to a polygon, is done exactly with
// Lambert's contour integral (the polygon first clipped to the receiving
// point's tangent half-space, where the formula holds); the outer one by a
// Gauss–Legendre product rule over the receiver. Sampling both integrals at
// points instead is useless for adjacent patches, whose integrand is singular
// along the shared edge. Visibility is not part of these functions.
#include <span>

#include <glm/glm.hpp>

#include "core/radiosity/gauss_legendre.h"

namespace illum {

// Polygons are flat and convex with 3 or 4 vertices, counter-clockwise seen
// from their front (the side their normal points to); they emit and receive on
// the front only. World units; results are dimensionless.

// Unit normal (v1 - v0) x (v2 - v0) normalized, from the polygon's vertices
// (Newell's method, robust for quads); the zero vector when degenerate.
glm::dvec3 polygon_normal(std::span<const glm::dvec3> polygon);
double polygon_area(std::span<const glm::dvec3> polygon);

// Form factor from a differential area at `p` with unit normal `n` to the
// polygon: F = (1/2pi) sum_k gamma_k n . (R_{k+1} x R_k)/|R_{k+1} x R_k| over
// the edges of the polygon clipped to {x : n.(x - p) >= 0}, R_k = v_k - p and
// gamma_k the angle between R_k and R_{k+1} (Lambert 1760; Baum, Rushmeier &
// Winget 1989). 0 when p is not in front of the polygon. Polygons of up to 8
// vertices are accepted.
double point_polygon_form_factor(const glm::dvec3& p, const glm::dvec3& n,
                                 std::span<const glm::dvec3> polygon);
// The same with the polygon's unit normal (polygon_normal) given, for callers
// that evaluate many points against one polygon.
double point_polygon_form_factor(const glm::dvec3& p, const glm::dvec3& n, std::span<const glm::dvec3> polygon,
                                 const glm::dvec3& polygon_unit_normal);

// Calls visit(point, weight) for the points of an order x order Gauss–Legendre
// product rule over a triangle (collapsed square, Duffy's map) or planar quad
// (bilinear map); the weights include the Jacobian, so they sum to the area.
template <class Visit>
void for_each_quadrature_point(std::span<const glm::dvec3> polygon, int order, Visit&& visit) {
  const GaussLegendreRule rule = gauss_legendre(order);
  const glm::dvec3& p0 = polygon[0];
  const glm::dvec3& p1 = polygon[1];
  const glm::dvec3& p2 = polygon[2];
  if (polygon.size() == 3) {
    // x(u, v) = p0 + u (p1 - p0) + u v (p2 - p1), |dx/du x dx/dv| = 2 A u.
    const double two_area = glm::length(glm::cross(p1 - p0, p2 - p0));
    for (int a = 0; a < order; ++a) {
      const double u = rule.nodes[a];
      for (int b = 0; b < order; ++b) {
        const double v = rule.nodes[b];
        visit(p0 + u * (p1 - p0) + u * v * (p2 - p1), rule.weights[a] * rule.weights[b] * two_area * u);
      }
    }
    return;
  }
  // x(u, v) = bilinear over p0, p1, p2, p3 (p3 adjacent to p0).
  const glm::dvec3& p3 = polygon[3];
  for (int a = 0; a < order; ++a) {
    const double u = rule.nodes[a];
    for (int b = 0; b < order; ++b) {
      const double v = rule.nodes[b];
      const glm::dvec3 du = (1.0 - v) * (p1 - p0) + v * (p2 - p3);
      const glm::dvec3 dv = (1.0 - u) * (p3 - p0) + u * (p2 - p1);
      const glm::dvec3 x = (1.0 - u) * (1.0 - v) * p0 + u * (1.0 - v) * p1 + u * v * p2 + (1.0 - u) * v * p3;
      visit(x, rule.weights[a] * rule.weights[b] * glm::length(glm::cross(du, dv)));
    }
  }
}

// F from `receiver` to `source`, unoccluded: the outer integral by the
// order x order rule above (1 <= order <= kMaxGaussLegendreOrder), the inner
// one exact. Reciprocity A_i F_ij = A_j F_ji holds to the accuracy of the rule.
double polygon_form_factor(std::span<const glm::dvec3> receiver, std::span<const glm::dvec3> source,
                           int order);

// The same integral with the smallest and largest point-to-polygon factor
// met at the quadrature points: how much the kernel varies over the
// receiver, which decides whether the receiver can take the link's average
// factor for all of its parts (Hanrahan, Salzman & Aupperle 1991: refine
// until the transfer is nearly constant over the receiver).
struct FactorSpread {
  double mean = 0.0, min = 0.0, max = 0.0;
};
FactorSpread polygon_form_factor_spread(std::span<const glm::dvec3> receiver, std::span<const glm::dvec3> source,
                                        int order);

// A Gauss–Legendre order for the outer integral that grows with the
// receiver's size over its distance to the source (2 diameter / gap, the gap
// from the receiver's centre to the source's nearest corner or centre),
// clamped to [min_order, max_order]: far pairs need few points, a receiver
// next to its source many (the kernel changes quickly near a shared edge).
int adaptive_quadrature_order(std::span<const glm::dvec3> receiver, std::span<const glm::dvec3> source,
                              int min_order, int max_order);

}  // namespace illum
