#include "core/radiosity/form_factor.h"

#include <array>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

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

  // Vertices relative to p, clipped to the receiver's tangent half-space
  // n.R >= 0 (Sutherland–Hodgman against one plane): the contour integral
  // counts the part below the tangent plane negatively, which is not light
  // the receiver gets.
  std::array<glm::dvec3, kMaxIn + 1> r{};
  std::size_t count = 0;
  const std::size_t m = polygon.size();
  for (std::size_t k = 0; k < m; ++k) {
    const glm::dvec3 a = polygon[k] - p;
    const glm::dvec3 b = polygon[(k + 1) % m] - p;
    const double da = glm::dot(n, a), db = glm::dot(n, b);
    if (da >= 0.0) r[count++] = a;
    if ((da >= 0.0) != (db >= 0.0)) {
      const double t = da / (da - db);
      glm::dvec3 x = a + t * (b - a);
      x -= glm::dot(n, x) * n;  // exactly on the plane
      r[count++] = x;
    }
  }
  if (count < 3) return 0.0;

  double sum = 0.0;
  for (std::size_t k = 0; k < count; ++k) {
    const glm::dvec3& a = r[k];
    const glm::dvec3& b = r[(k + 1) % count];
    const glm::dvec3 c = glm::cross(b, a);
    const double len = glm::length(c);
    if (len <= 0.0) continue;  // collinear with p: contributes nothing
    const double gamma = std::atan2(len, glm::dot(a, b));
    sum += gamma * glm::dot(n, c) / len;
  }
  return std::max(0.0, sum / (2.0 * std::numbers::pi));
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
  double diameter = 0.0;
  for (const glm::dvec3& p : receiver) diameter = std::max(diameter, 2.0 * glm::length(p - cr));
  // The distance from the receiver's centre to the nearest source corner or
  // the source's centre: small next to a shared edge or a contact.
  double gap = glm::length(cs - cr);
  for (const glm::dvec3& p : source) gap = std::min(gap, glm::length(p - cr));
  if (!(gap > 0.0)) return max_order;
  const double wanted = std::ceil(2.0 * diameter / gap);
  return static_cast<int>(std::clamp(wanted, static_cast<double>(min_order), static_cast<double>(max_order)));
}

}  // namespace illum
