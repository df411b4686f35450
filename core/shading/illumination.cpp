#include "core/shading/illumination.h"

#include <cmath>

namespace illum {

std::vector<PreparedLight> prepare_lights(const Scene& scene) {
  const glm::mat4& world_from_camera = scene.camera.world_from_camera;
  std::vector<PreparedLight> out;
  out.reserve(scene.lights.size());
  for (const Light& light : scene.lights) {
    PreparedLight p;
    // An eye-space light is given in camera coordinates: carrying it through
    // world_from_camera is what glLightfv does with the identity modelview.
    auto to_world_point = [&](glm::vec3 v) {
      return light.eye_space ? glm::vec3(world_from_camera * glm::vec4(v, 1.0f)) : v;
    };
    auto to_world_dir = [&](glm::vec3 v) {
      const glm::vec3 w = light.eye_space ? glm::vec3(world_from_camera * glm::vec4(v, 0.0f)) : v;
      return glm::normalize(w);
    };
    if (const auto* pl = std::get_if<PointLight>(&light.kind)) {
      p.kind = PreparedLight::Kind::point;
      p.position = to_world_point(pl->position);
    } else if (const auto* dl = std::get_if<DirectionalLight>(&light.kind)) {
      p.kind = PreparedLight::Kind::directional;
      p.direction = to_world_dir(dl->direction);
    } else if (const auto* sl = std::get_if<SpotLight>(&light.kind)) {
      p.kind = PreparedLight::Kind::spot;
      p.position = to_world_point(sl->position);
      p.direction = to_world_dir(sl->direction);
      p.cos_cutoff = std::cos(glm::radians(sl->cutoff));
      p.exponent = sl->exponent;
    }
    p.color = light.color;
    p.ambient = light.ambient;
    p.diffuse = light.diffuse_color();
    p.specular = light.specular_color();
    p.attenuation = light.attenuation;
    p.linear_falloff = light.falloff == Falloff::linear;
    out.push_back(p);
  }
  return out;
}

namespace {

IlluminationModel make_model(const Scene& scene) {
  if (scene.render.model == Model::opengl) {
    const glm::mat4& world_from_camera = scene.camera.world_from_camera;
    const glm::vec3 backward = glm::normalize(glm::vec3(world_from_camera[2]));
    return OpenGLModel(scene.ambient, scene.render.local_viewer, backward, glm::vec3(world_from_camera[3]));
  }
  return PhongModel(scene.ambient);
}

}  // namespace

Illumination::Illumination(const Scene& scene)
    : lights_(prepare_lights(scene)),
      model_(make_model(scene)),
      kind_(scene.render.model),
      reverses_back_faces_(scene.render.model == Model::phong || scene.render.two_sided) {}

Rgb Illumination::unshadowed(const SurfacePoint& p, const Material& m) const {
  return std::visit([&](const auto& model) { return model.unshadowed(lights_, p, m); }, model_);
}

Rgb Illumination::direct(std::size_t i, const SurfacePoint& p, const Material& m) const {
  return std::visit([&](const auto& model) { return model.direct(lights_[i], p, m); }, model_);
}

Illumination::LightTerms Illumination::light_terms(std::size_t i, const SurfacePoint& p, const Material& m) const {
  return std::visit(
      [&](const auto& model) {
        // The factors and the specular power once for both.
        const LightFactors f = model.light_factors(lights_[i], p);
        if (f.specular_scale == 0.0f) return LightTerms{};
        const float power = specular_power(f, m);
        return LightTerms{model.direct_with(f, power, lights_[i], m),
                          model.direct_terms_with(f, power, lights_[i], m)};
      },
      model_);
}

UnshadowedTerms Illumination::unshadowed_terms(const SurfacePoint& p, const Material& m) const {
  return std::visit([&](const auto& model) { return model.unshadowed_terms(lights_, p, m); }, model_);
}

Rgb Illumination::shade(const SurfacePoint& p, const Material& m) const {
  return std::visit([&](const auto& model) { return shade_point(model, lights_, p, m); }, model_);
}

}  // namespace illum
