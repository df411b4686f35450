#include "core/radiosity/direct_light.h"

#include <algorithm>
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

namespace illum {

Scene LampDisplay::diffuse_only(const Scene& scene) {
  // The integrator takes the geometry (uvs included) from the SceneGeometry,
  // materials, lamps and settings from the scene: the objects are not copied.
  Scene s;
  s.version = scene.version;
  s.camera = scene.camera;
  s.background = scene.background;
  s.render = scene.render;
  s.render.max_depth = 0;
  s.lights = scene.lights;
  for (Light& l : s.lights) {
    l.ambient = Rgb(0.0f);
    l.specular = Rgb(0.0f);
  }
  s.materials.reserve(scene.materials.size());
  for (const Material& m : scene.materials) {
    Material d;
    d.name = m.name;
    d.kd = m.kd;
    d.kd_texture = m.kd_texture;
    d.ks = Rgb(0.0f);
    d.ka = Rgb(0.0f);
    s.materials.push_back(std::move(d));
  }
  return s;
}

LampDisplay::LampDisplay(const Scene& scene, const SceneGeometry& geometry, const RayScene& rays)
    : scene_(diffuse_only(scene)), illumination_(scene_), integrator_(scene_, geometry, rays, illumination_) {}

void LampDisplay::shade(std::span<const Ray> rays, std::span<RayScene::Hit> hits, std::span<Rgb> radiance,
                        RayCounts& counts, const Progress& stop) const {
  TraceRequest request;
  request.rays = rays;
  request.coherence = RayCoherence::coherent;
  request.stop = &stop;
  request.kept = KeptHits::reuse;
  request.kept_hits = hits;
  std::vector<std::uint8_t> hit(rays.size());
  integrator_.trace(request, {radiance, hit, counts});
}

}  // namespace illum
