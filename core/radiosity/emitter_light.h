#pragma once
// Emitting patches as area lights for the two-pass display (issue 13). The
// light an emitting surface sends straight to a receiving point changes
// quickly near the emitter and at shadow edges, faster than any mesh of
// piecewise constant leaves follows, so the two-pass display evaluates it
// per pixel, as it does the lamps' (LampDisplay, direct_light.h), and
// interpolates only the solution's indirect part.
//
// The irradiance from a uniformly emitting polygon j at a point p facing n is
// E_j F(p -> j) V_j(p): F is Lambert's exact point-to-polygon factor
// (form_factor.h; the kernel's singularity next to the emitter is in it
// exactly) and V_j the visible fraction, estimated from shadow feelers to
// stratified points q_s of the polygon, each weighted by the kernel it
// stands for, cos(p) cos(q) / r^2 (a ratio estimator: exact wherever the
// emitter is wholly visible or wholly hidden, noisy only in penumbrae). The
// points are jittered by a hash of the receiving point, so the result is
// the same for any thread count and any tile order.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "core/radiosity/patch_mesh.h"
#include "core/raytrace/ray_scene.h"
#include "core/scene/scene.h"

namespace illum {

class EmitterLight {
 public:
  // More emitting roots than this (a scene where most surfaces glow, such as
  // a furnace test) are left to the solution: their light is smooth, and a
  // per-pixel gather over all of them would cost more than the solve.
  static constexpr std::size_t kMaxEmitters = 64;

  EmitterLight() = default;
  // The emitting roots of `patches` (a material emission above 0 in some
  // channel), unless there are more than kMaxEmitters; `feelers` shadow
  // feelers per emitter and receiving point (at least 1).
  EmitterLight(const PatchMesh& patches, std::span<const Material> materials, int feelers);

  bool empty() const { return emitters_.empty(); }
  std::size_t size() const { return emitters_.size(); }
  // Whether root `root` is one of the gathered emitters.
  bool gathers(std::uint32_t root) const { return !emitters_.empty() && is_emitter_[root] != 0; }

  // A receiving point: on root `root` (its front faces `normal`, unit).
  struct Receiver {
    glm::vec3 p{0.0f};
    glm::vec3 normal{0.0f};
    std::uint32_t root = kNoIndex;  // kNoIndex: nothing there (out[k] = 0)
  };
  // out[k]: the irradiance the gathered emitters send receivers[k] directly,
  // in units of emission (B = E + rho H). Adds the feelers cast to `feelers`.
  void irradiance(const RayScene& rays, std::span<const Receiver> receivers, std::span<Rgb> out,
                  std::uint64_t& feelers) const;
  // The mean irradiance over `polygon` (a leaf of root `root`, front facing
  // `normal`): per emitter its form factor, the outer integral by
  // Gauss–Legendre with the order growing near the emitter
  // (polygon_form_factor, exact as the links' are), times the visible
  // fraction that feelers from `points` on the leaf find (each point
  // weighted by its own factor).
  Rgb polygon_irradiance(const RayScene& rays, std::span<const glm::dvec3> polygon, const glm::vec3& normal,
                         std::uint32_t root, std::span<const glm::dvec3> points, std::uint64_t& feelers) const;

 private:
  struct Emitter {
    std::uint32_t root = 0;
    int sides = 4;
    std::array<glm::dvec3, 4> polygon{};
    glm::dvec3 normal{0.0};
    Rgb emission{0.0f};
  };
  // One receiver's feelers to one emitter: appended to `segments`, with the
  // kernel weight of each in `weights`; returns Lambert's factor (0: no
  // feelers were added).
  double add_feelers(const RayScene& rays, const Receiver& r, const Emitter& e, std::uint32_t seed,
                     std::vector<RayScene::Segment>& segments, std::vector<float>& weights) const;

  // The kernel-weighted share of the grid_ x grid_ feelers from `first` on
  // that are not blocked.
  double visible_fraction(std::span<const float> weights, std::span<const std::uint8_t> blocked,
                          std::size_t first) const;

  std::vector<Emitter> emitters_;
  std::vector<std::uint8_t> is_emitter_;  // per root
  int grid_ = 4;                          // feelers per emitter: grid_ x grid_
};

}  // namespace illum
