#pragma once
// Point, spot and directional lamps as sources for radiosity (issue 5, step
// 3): the light they send straight to a surface point, behind shadow feelers,
// enters the solve as irradiance H in B = E + rho (H + sum_j F_ij B_j).
#include <cstdint>

#include <glm/glm.hpp>

#include "core/raytrace/ray_scene.h"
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

}  // namespace illum
