#include "core/radiosity/form_factor.h"

#include <array>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <emmintrin.h>

#include "core/util/error.h"

namespace illum {

glm::dvec3 polygon_normal(std::span<const glm::dvec3> polygon) {
  // Newell's method: the sum of edge cross products is 2 A n for any planar
  // polygon, whatever vertex is taken as the fan centre.
  glm::dvec3 sum(0.0);
  for (std::size_t k = 0; k < polygon.size(); ++k)
    sum += glm::cross(polygon[k], polygon[(k + 1) % polygon.size()]);
  const double len = glm::length(sum);
  return len > 0.0 ? sum / len : glm::dvec3(0.0);
}

double polygon_area(std::span<const glm::dvec3> polygon) {
  glm::dvec3 sum(0.0);
  for (std::size_t k = 0; k < polygon.size(); ++k)
    sum += glm::cross(polygon[k], polygon[(k + 1) % polygon.size()]);
  return 0.5 * glm::length(sum);
}

namespace {
constexpr std::size_t kMaxIn = 8;

void check_polygon(std::span<const glm::dvec3> polygon) {
  if (polygon.size() < 3 || polygon.size() > kMaxIn)
    throw Error(Status::invalid_argument, "point_polygon_form_factor", "a polygon needs 3 to 8 vertices");
}

// Two doubles in one SSE2 register (a GCC / Clang vector extension, as in
// radiosity_solver.cpp): two edges of a contour at once. Each lane does
// exactly the scalar operations, so the result does not depend on which
// lane an edge falls in.
using DoublePair = double __attribute__((vector_size(16)));
using MaskPair = long long __attribute__((vector_size(16)));

DoublePair select(MaskPair m, DoublePair a, DoublePair b) { return m ? a : b; }
DoublePair splat(double v) { return DoublePair{v, v}; }

// atan2(y, x) t / y per lane for y > 0, 0 for y = 0: an edge's angle
// gamma = atan2(|R_k+1 x R_k|, R_k . R_k+1), in [0, pi], times t / y = the
// cosine of its plane's normal with the receiver's. The arctangent is
// Cephes' (Moshier, "Methods and Programs for Mathematical Functions", 1989;
// the same reduction and rational approximation as Go's math.Atan): the
// argument reduced to |z| <= 0.66 by atan u = pi/2 - atan(1/u) above
// tan(3 pi/8) and atan u = pi/4 + atan((u - 1)/(u + 1)) between, then
// z + z^3 P(z^2)/Q(z^2), relative error under 2e-16; the division by Q and
// the one by y are done as one. Plain arithmetic, no branches: the same bits
// on every x86-64, where libm's atan2 picks an FMA variant at run time and
// saves and restores the rounding mode on each call (measured: over half of
// a Cornell box's link refinement was atan2).
DoublePair weighted_angle(DoublePair y, DoublePair x, DoublePair t) {
  constexpr double kTan3PiOver8 = 2.41421356237309504880;
  constexpr double kMoreBits = 6.123233995736765886130e-17;  // pi/2 - double(pi/2)
  constexpr double kPi = std::numbers::pi;
  const MaskPair negative = x < 0.0;
  const DoublePair ax = select(negative, -x, x);
  const MaskPair steep = y > kTan3PiOver8 * ax, flat = y <= 0.66 * ax;
  const DoublePair num = select(steep, -ax, select(flat, y, y - ax));
  const DoublePair den = select(steep, y, select(flat, ax, y + ax));
  const DoublePair base = select(steep, splat(0.5 * kPi), select(flat, splat(0.0), splat(0.25 * kPi)));
  const DoublePair more = select(steep, splat(kMoreBits), select(flat, splat(0.0), splat(0.5 * kMoreBits)));
  const DoublePair z = num / den;
  const DoublePair z2 = z * z;
  const DoublePair p = (((-8.750608600031904122785e-01 * z2 - 1.615753718733365076637e+01) * z2 -
                         7.500855792314704667340e+01) * z2 - 1.228866684490136173410e+02) * z2 -
                       6.485021904942025371773e+01;
  const DoublePair q = ((((z2 + 2.485846490142306297962e+01) * z2 + 1.650270098316988542046e+02) * z2 +
                         4.328810604912902668951e+02) * z2 + 4.853903996359136964868e+02) * z2 +
                       1.945506571482613964425e+02;  // >= 194 for real z
  // angle = base + z + more + z^3 P / Q, or pi minus that for x < 0, times
  // t / y: (main Q + z^3 P) t / (Q y).
  const DoublePair sign = select(negative, splat(-1.0), splat(1.0));
  const DoublePair main = select(negative, splat(kPi), splat(0.0)) + sign * (base + (z + more));
  const DoublePair weighted = (main * q + sign * (z * z2 * p)) * t / (q * y);
  return select(y > 0.0, weighted, splat(0.0));
}

// Lambert's sum over the closed contour r[0..count) (vertices relative to
// the receiving point, all on or above its tangent plane; count is at most
// kMaxIn + 1 after clipping). r holds two more entries, which this sets to
// r[0] and r[1], so that edges go in pairs without wrapping; the terms are
// added in edge order.
double contour_sum(std::array<glm::dvec3, kMaxIn + 3>& r, std::size_t count, const glm::dvec3& n) {
  r[count] = r[0];
  r[count + 1] = r[1];
  std::array<double, kMaxIn + 2> term;
  for (std::size_t k = 0; k < count; k += 2) {
    const glm::dvec3 &a0 = r[k], &a1 = r[k + 1], &b1 = r[k + 2];
    const DoublePair ax{a0.x, a1.x}, ay{a0.y, a1.y}, az{a0.z, a1.z};
    const DoublePair bx{a1.x, b1.x}, by{a1.y, b1.y}, bz{a1.z, b1.z};
    // c = b x a, as glm::cross(b, a).
    const DoublePair cx = by * az - ay * bz, cy = bz * ax - az * bx, cz = bx * ay - ax * by;
    const DoublePair len = _mm_sqrt_pd(cx * cx + cy * cy + cz * cz);
    const DoublePair dot = ax * bx + ay * by + az * bz;
    const DoublePair towards = n.x * cx + n.y * cy + n.z * cz;
    // Collinear with p (len 0): the edge contributes nothing.
    const DoublePair t = weighted_angle(len, dot, towards);
    term[k] = t[0];
    term[k + 1] = t[1];
  }
  double sum = 0.0;
  for (std::size_t k = 0; k < count; ++k) sum += term[k];
  return std::max(0.0, sum / (2.0 * std::numbers::pi));
}
}  // namespace

double point_polygon_form_factor(const glm::dvec3& p, const glm::dvec3& n,
                                 std::span<const glm::dvec3> polygon) {
  check_polygon(polygon);
  return point_polygon_form_factor(p, n, polygon, polygon_normal(polygon));
}

double point_polygon_form_factor(const glm::dvec3& p, const glm::dvec3& n, std::span<const glm::dvec3> polygon,
                                 const glm::dvec3& source_normal) {
  check_polygon(polygon);
  // One-sided source: p must be in front of the polygon's plane.
  if (glm::dot(p - polygon[0], source_normal) <= 0.0) return 0.0;

  // Vertices relative to p and their heights over the receiver's tangent
  // plane.
  const std::size_t m = polygon.size();
  std::array<glm::dvec3, kMaxIn + 3> r;
  std::array<double, kMaxIn> height;
  bool all_front = true, any_front = false;
  for (std::size_t k = 0; k < m; ++k) {
    r[k] = polygon[k] - p;
    height[k] = glm::dot(n, r[k]);
    all_front &= height[k] >= 0.0;
    any_front |= height[k] >= 0.0;
  }
  if (!any_front) return 0.0;
  if (all_front) return contour_sum(r, m, n);
  // Clipped to the receiver's tangent half-space n.R >= 0
  // (Sutherland–Hodgman against one plane): the contour integral counts the
  // part below the tangent plane negatively, which is not light the receiver
  // gets. The same vertices as an unclipped polygon's where nothing is cut.
  std::array<glm::dvec3, kMaxIn + 3> clipped;
  std::size_t count = 0;
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t j = k + 1 == m ? 0 : k + 1;
    const glm::dvec3& a = r[k];
    const glm::dvec3& b = r[j];
    const double da = height[k], db = height[j];
    if (da >= 0.0) clipped[count++] = a;
    if ((da >= 0.0) != (db >= 0.0)) {
      const double t = da / (da - db);
      glm::dvec3 x = a + t * (b - a);
      x -= glm::dot(n, x) * n;  // exactly on the plane
      clipped[count++] = x;
    }
  }
  if (count < 3) return 0.0;
  return contour_sum(clipped, count, n);
}

FactorSpread polygon_form_factor_spread(std::span<const glm::dvec3> receiver, std::span<const glm::dvec3> source,
                                        int order) {
  const glm::dvec3 n = polygon_normal(receiver);
  double integral = 0.0, area = 0.0;
  const glm::dvec3 source_normal = polygon_normal(source);
  FactorSpread out{0.0, std::numeric_limits<double>::max(), 0.0};
  for_each_quadrature_point(receiver, order, [&](const glm::dvec3& x, double w) {
    const double f = point_polygon_form_factor(x, n, source, source_normal);
    integral += w * f;
    area += w;
    out.min = std::min(out.min, f);
    out.max = std::max(out.max, f);
  });
  out.mean = area > 0.0 ? integral / area : 0.0;
  return out;
}

double polygon_form_factor(std::span<const glm::dvec3> receiver, std::span<const glm::dvec3> source,
                           int order) {
  return polygon_form_factor_spread(receiver, source, order).mean;
}

int adaptive_quadrature_order(std::span<const glm::dvec3> receiver, std::span<const glm::dvec3> source,
                              int min_order, int max_order) {
  glm::dvec3 cr(0.0), cs(0.0);
  for (const glm::dvec3& p : receiver) cr += p;
  for (const glm::dvec3& p : source) cs += p;
  cr /= static_cast<double>(receiver.size());
  cs /= static_cast<double>(source.size());
  // Squared lengths compared, one square root each: sqrt is correctly
  // rounded and monotonic, so the root of the largest square is exactly the
  // largest root.
  const auto squared = [](const glm::dvec3& d) { return glm::dot(d, d); };
  double radius2 = 0.0;
  for (const glm::dvec3& p : receiver) radius2 = std::max(radius2, squared(p - cr));
  const double diameter = 2.0 * std::sqrt(radius2);
  // The distance from the receiver's centre to the nearest source corner or
  // the source's centre: small next to a shared edge or a contact.
  double gap2 = squared(cs - cr);
  for (const glm::dvec3& p : source) gap2 = std::min(gap2, squared(p - cr));
  const double gap = std::sqrt(gap2);
  if (!(gap > 0.0)) return max_order;
  const double wanted = std::ceil(2.0 * diameter / gap);
  return static_cast<int>(std::clamp(wanted, static_cast<double>(min_order), static_cast<double>(max_order)));
}

}  // namespace illum
