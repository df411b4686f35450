#include "core/radiosity/direct_light.h"

#include <cmath>

namespace illum {

Rgb lamp_irradiance(const Illumination& illumination, const RayScene& scene, const glm::vec3& p,
                    const glm::vec3& normal, std::uint64_t& rays) {
  static const Material white = [] {
    Material m;
    m.kd = Rgb(1.0f);
    m.ks = Rgb(0.0f);
    return m;
  }();
  const auto& lights = illumination.lights();
  if (lights.empty()) return Rgb(0.0f);
  const SurfacePoint point{p, normal, normal};
  const glm::vec3 origin = scene.offset_ray_origin(p, normal, RayScene::Side::front);
  Rgb sum(0.0f);
  for (std::size_t i = 0; i < lights.size(); ++i) {
    const Rgb term = illumination.direct(i, point, white);
    if (term == Rgb(0.0f)) continue;
    const LightSample s = sample_light(lights[i], p);
    ++rays;
    const bool blocked = std::isfinite(s.distance) ? scene.occluded(origin, lights[i].position - origin, 1.0f)
                                                   : scene.occluded(origin, s.to_light);
    if (!blocked) sum += term;
  }
  return sum;
}

}  // namespace illum
