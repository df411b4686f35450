#include "core/radiosity/emitter_light.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "core/radiosity/form_factor.h"

namespace illum {
namespace {

std::uint64_t mix(std::uint64_t x) {  // splitmix64's finaliser (Steele, Lea & Flood 2014)
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// A point's own jitter seed: from its coordinates' bits, so that it does not
// depend on which thread or tile evaluates it.
std::uint32_t point_seed(const glm::vec3& p) {
  const std::uint64_t a = std::bit_cast<std::uint32_t>(p.x), b = std::bit_cast<std::uint32_t>(p.y),
                      c = std::bit_cast<std::uint32_t>(p.z);
  return static_cast<std::uint32_t>(mix(a ^ mix(b ^ mix(c))));
}

double unit_random(std::uint64_t seed, std::uint64_t index) {
  return static_cast<double>(mix(seed * 0x9e3779b97f4a7c15ull + index) >> 11) * 0x1.0p-53;
}

// The point of a polygon at (u, v) in [0, 1]^2 and the Jacobian |dx/du x
// dx/dv| there, by the maps of for_each_quadrature_point (form_factor.h):
// bilinear over a quad, the collapsed square over a triangle.
glm::dvec3 polygon_point(const std::array<glm::dvec3, 4>& q, int sides, double u, double v, double& jacobian) {
  if (sides == 3) {
    jacobian = glm::length(glm::cross(q[1] - q[0], q[2] - q[0])) * u;
    return q[0] + u * (q[1] - q[0]) + u * v * (q[2] - q[1]);
  }
  const glm::dvec3 du = (1.0 - v) * (q[1] - q[0]) + v * (q[2] - q[3]);
  const glm::dvec3 dv = (1.0 - u) * (q[3] - q[0]) + u * (q[2] - q[1]);
  jacobian = glm::length(glm::cross(du, dv));
  return (1.0 - u) * (1.0 - v) * q[0] + u * (1.0 - v) * q[1] + u * v * q[2] + (1.0 - u) * v * q[3];
}

}  // namespace

EmitterLight::EmitterLight(const PatchMesh& patches, std::span<const Material> materials, int feelers)
    : grid_(std::max(1, static_cast<int>(std::lround(std::sqrt(static_cast<double>(std::max(1, feelers))))))) {
  std::vector<Emitter> found;
  for (std::uint32_t r = 0; r < patches.roots.size(); ++r) {
    const PatchRoot& root = patches.roots[r];
    const Rgb e = materials[root.material].emission;
    if (!(std::max({e.x, e.y, e.z}) > 0.0f)) continue;
    if (found.size() == kMaxEmitters) return;  // too many: all are left to the solution
    Emitter em;
    em.root = r;
    em.sides = root.sides;
    for (int k = 0; k < root.sides; ++k) em.polygon[k] = glm::dvec3(root.corners[k]);
    em.normal = glm::dvec3(root.normal);
    em.emission = e;
    found.push_back(em);
  }
  emitters_ = std::move(found);
  if (emitters_.empty()) return;
  is_emitter_.assign(patches.roots.size(), 0);
  for (const Emitter& e : emitters_) is_emitter_[e.root] = 1;
}

double EmitterLight::add_feelers(const RayScene& rays, const Receiver& r, const Emitter& e, std::uint32_t seed,
                                 std::vector<RayScene::Segment>& segments, std::vector<float>& weights) const {
  const glm::dvec3 p(r.p), n(r.normal);
  const double factor = point_polygon_form_factor(p, n, std::span(e.polygon.data(), e.sides), e.normal);
  if (!(factor > 0.0)) return 0.0;
  const glm::vec3 origin = rays.offset_ray_origin(r.p, r.normal, RayScene::Side::front);
  const double cell = 1.0 / grid_;
  for (int i = 0; i < grid_; ++i)
    for (int j = 0; j < grid_; ++j) {
      const std::uint64_t s = static_cast<std::uint64_t>(i * grid_ + j);
      const double u = (i + unit_random(seed, 2 * s)) * cell, v = (j + unit_random(seed, 2 * s + 1)) * cell;
      double jacobian = 0.0;
      const glm::dvec3 q = polygon_point(e.polygon, e.sides, u, v, jacobian);
      const glm::dvec3 d = q - p;
      const double r2 = glm::dot(d, d);
      const double cosines = std::max(0.0, glm::dot(n, d)) * std::max(0.0, -glm::dot(e.normal, d));
      // The emitter's own surface must not block: the feeler ends just in
      // front of it.
      const glm::vec3 end = rays.offset_ray_origin(glm::vec3(q), glm::vec3(e.normal), RayScene::Side::front);
      segments.push_back({origin, end - origin, 1.0f});
      weights.push_back(static_cast<float>(r2 > 0.0 ? cosines / (r2 * r2) * jacobian : 0.0));
    }
  return factor;
}

void EmitterLight::irradiance(const RayScene& rays, std::span<const Receiver> receivers, std::span<Rgb> out,
                              std::uint64_t& feelers) const {
  std::fill(out.begin(), out.end(), Rgb(0.0f));
  if (emitters_.empty()) return;
  struct Term {
    std::uint32_t receiver, emitter, first;
    double factor;
  };
  constexpr std::size_t kChunk = 128;  // receivers whose feelers are traced as one stream
  std::vector<RayScene::Segment> segments;
  std::vector<float> weights;
  std::vector<std::uint8_t> blocked;
  std::vector<Term> terms;
  for (std::size_t begin = 0; begin < receivers.size(); begin += kChunk) {
    segments.clear();
    weights.clear();
    terms.clear();
    for (std::size_t k = begin; k < std::min(receivers.size(), begin + kChunk); ++k) {
      const Receiver& r = receivers[k];
      if (r.root == kNoIndex) continue;
      const std::uint32_t seed = point_seed(r.p);
      for (std::uint32_t j = 0; j < emitters_.size(); ++j) {
        if (emitters_[j].root == r.root) continue;  // a flat patch does not light itself
        const std::uint32_t first = static_cast<std::uint32_t>(segments.size());
        const double f = add_feelers(rays, r, emitters_[j], seed ^ j, segments, weights);
        if (f > 0.0) terms.push_back({static_cast<std::uint32_t>(k), j, first, f});
      }
    }
    blocked.assign(segments.size(), 0);
    rays.occluded(segments, blocked, {}, {}, false);
    feelers += segments.size();
    for (const Term& t : terms)
      out[t.receiver] += emitters_[t.emitter].emission *
                         static_cast<float>(t.factor * visible_fraction(weights, blocked, t.first));
  }
}

double EmitterLight::visible_fraction(std::span<const float> weights, std::span<const std::uint8_t> blocked,
                                      std::size_t first) const {
  const std::size_t count = static_cast<std::size_t>(grid_ * grid_);
  double all = 0.0, seen = 0.0;
  int open = 0;
  for (std::size_t s = first; s < first + count; ++s) {
    all += weights[s];
    seen += blocked[s] ? 0.0 : weights[s];
    open += blocked[s] ? 0 : 1;
  }
  // No feeler point faces the receiver (only a sliver of the emitter does):
  // the unweighted fraction.
  return all > 0.0 ? seen / all : static_cast<double>(open) / static_cast<double>(count);
}

Rgb EmitterLight::polygon_irradiance(const RayScene& rays, std::span<const glm::dvec3> polygon,
                                     const glm::vec3& normal, std::uint32_t root, std::span<const glm::dvec3> points,
                                     std::uint64_t& feelers) const {
  std::vector<RayScene::Segment> segments;
  std::vector<float> weights;
  std::vector<std::uint8_t> blocked;
  std::vector<double> point_factor;
  Rgb sum(0.0f);
  for (std::uint32_t j = 0; j < emitters_.size(); ++j) {
    const Emitter& e = emitters_[j];
    if (e.root == root) continue;
    const std::span<const glm::dvec3> source(e.polygon.data(), e.sides);
    const double factor = polygon_form_factor(polygon, source, adaptive_quadrature_order(polygon, source, 2, 10));
    if (!(factor > 0.0)) continue;
    segments.clear();
    weights.clear();
    point_factor.clear();
    for (const glm::dvec3& p : points) {
      const Receiver r{glm::vec3(p), normal, root};
      point_factor.push_back(add_feelers(rays, r, e, point_seed(r.p) ^ j, segments, weights));
    }
    blocked.assign(segments.size(), 0);
    rays.occluded(segments, blocked, {}, {}, false);
    feelers += segments.size();
    double all = 0.0, seen = 0.0;
    std::size_t first = 0;
    for (double f : point_factor) {
      if (f == 0.0) continue;
      all += f;
      seen += f * visible_fraction(weights, blocked, first);
      first += static_cast<std::size_t>(grid_ * grid_);
    }
    sum += e.emission * static_cast<float>(factor * (all > 0.0 ? seen / all : 1.0));
  }
  return sum;
}

}  // namespace illum
