#pragma once
// Point, spot and directional lamps as sources for radiosity (issue 5, step
// 3): the light they send straight to a surface point, behind shadow feelers,
// enters the solve as irradiance H in B = E + rho (H + sum_j F_ij B_j).
// The two-pass display (issue 13) evaluates the same light per pixel through
// the ray tracer instead (LampDisplay).
#include <cstdint>
#include <span>

#include <glm/glm.hpp>

#include "core/raytrace/ray_scene.h"
#include "core/raytrace/ray_tracer.h"
#include "core/shading/illumination.h"

namespace illum {

// The irradiance the lamps of `illumination` give a surface at `p` facing
// `normal` (unit): each lamp's diffuse term of the scene's illumination model
// for a white (kd = 1, ks = 0) surface, so that a lamp-lit radiosity patch is
// as bright as the same surface under the raster and ray-traced methods, and
// nothing where the shadow feeler from p to the lamp is blocked. Adds the
// feelers cast to `rays`.
Rgb lamp_irradiance(const Illumination& illumination, const RayScene& scene, const glm::vec3& p,
                    const glm::vec3& normal, std::uint64_t& rays);

// The lamps' direct diffuse light at the first hits of primary rays, exactly
// as the ray tracer shades it (its WhittedIntegrator, on a copy of the
// scene's lamps and camera whose materials keep only kd: no specular,
// ambient, emission, reflection or transmission, no secondary rays; area
// lights soften their shadows as there). The first pass of the two-pass
// display: the second adds the radiosity solution's indirect light.
class LampDisplay {
 public:
  LampDisplay(const Scene& scene, const SceneGeometry& geometry, const RayScene& rays);
  // radiance[k] for rays[k] whose nearest hits are hits[k] (not intersected
  // again); feelers are added to `counts`.
  void shade(std::span<const Ray> rays, std::span<RayScene::Hit> hits, std::span<Rgb> radiance,
             RayCounts& counts, const Progress& stop) const;

 private:
  static Scene diffuse_only(const Scene& scene);
  Scene scene_;
  Illumination illumination_;
  WhittedIntegrator integrator_;
};

}  // namespace illum
