#pragma once
// The optics of Whitted ray tracing: perfect specular reflection, Snell's law
// and the Fresnel reflectance of a dielectric.
#include <algorithm>
#include <cmath>
#include <optional>

#include <glm/glm.hpp>

namespace illum {

// The direction of perfect specular reflection of `d` about the unit normal
// `n` (either orientation): r = d - 2 (d.n) n. Unit when d is.
inline glm::vec3 reflect_direction(const glm::vec3& d, const glm::vec3& n) {
  return d - 2.0f * glm::dot(d, n) * n;
}

// Snell's law, n sin(phi) = n' sin(phi') (the seed: "Transparency and
// Refraction"), for unit `d` arriving at a surface with unit normal `n`
// facing the incoming ray (d.n < 0) and eta = n / n' (the index of the side
// the ray comes from over the index of the side it enters). With
// cos(phi) = -d.n and cos^2(phi') = 1 - eta^2 (1 - cos^2(phi)), the
// transmitted direction is  t = eta d + (eta cos(phi) - cos(phi')) n  (unit).
// Empty past the critical angle (cos^2(phi') < 0): total internal reflection.
inline std::optional<glm::vec3> refract_direction(const glm::vec3& d, const glm::vec3& n, float eta) {
  const float cos_i = std::min(-glm::dot(d, n), 1.0f);
  const float cos2_t = 1.0f - eta * eta * (1.0f - cos_i * cos_i);
  if (cos2_t < 0.0f) return std::nullopt;
  return eta * d + (eta * cos_i - std::sqrt(cos2_t)) * n;
}

// The exact Fresnel reflectance of a smooth dielectric boundary for
// unpolarized light (Born & Wolf, Principles of Optics, section 1.5.2): the
// mean of the s- and p-polarized power reflectances
//   r_s = (n1 cos i - n2 cos t) / (n1 cos i + n2 cos t)
//   r_p = (n1 cos t - n2 cos i) / (n1 cos t + n2 cos i)
//   F = (r_s^2 + r_p^2) / 2
// with cos i the cosine of the angle of incidence (in [0,1]), n1 the index
// of the incoming side and n2 that of the other side; 1 past the critical
// angle. Rises from ((n1-n2)/(n1+n2))^2 at normal incidence to 1 at grazing.
inline float fresnel_reflectance(float cos_i, float n1, float n2) {
  if (n1 == n2) return 0.0f;  // no boundary (and no 0/0 at grazing incidence)
  cos_i = std::clamp(cos_i, 0.0f, 1.0f);
  const float sin_t = n1 / n2 * std::sqrt(std::max(0.0f, 1.0f - cos_i * cos_i));
  if (sin_t >= 1.0f) return 1.0f;
  const float cos_t = std::sqrt(std::max(0.0f, 1.0f - sin_t * sin_t));
  const float rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
  const float rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
  return 0.5f * (rs * rs + rp * rp);
}

}  // namespace illum
