#pragma once
// The illumination models applied at a shaded point: Phong's model and the
// OpenGL fixed-pipeline model (a small closed set, held as a std::variant).
// Everything is evaluated in world space. The camera is rigid, so distances
// and angles equal the eye-space ones of OpenGL 2.1 section 2.14.1.
#include <cmath>
#include <limits>
#include <variant>
#include <vector>

#include <glm/glm.hpp>

#include "core/scene/scene.h"

namespace illum {

// A point being shaded. `normal` is unit and already faces the side being lit
// (renderers flip it for back faces as Illumination::reverses_back_faces says).
// `to_eye` is the unit vector from the point towards the eye (for an
// orthographic camera, the camera's backward axis).
struct SurfacePoint {
  glm::vec3 position;
  glm::vec3 normal;
  glm::vec3 to_eye;
};

// A light in world space with everything both models need precomputed.
struct PreparedLight {
  enum class Kind { point, directional, spot };
  Kind kind = Kind::point;
  glm::vec3 position{0.0f};
  glm::vec3 direction{0.0f, 0.0f, -1.0f};  // unit, the way light travels
  float cos_cutoff = -1.0f;               // spot: cos(cutoff)
  float exponent = 0.0f;                  // spot exponent
  Rgb color{1.0f}, ambient{0.0f}, diffuse{1.0f}, specular{1.0f};
  glm::vec3 attenuation{1.0f, 0.0f, 0.0f};  // kc, kl, kq
  bool linear_falloff = false;              // Phong's 1/d
};

// Direction and distance from a point to a light, for the models and for
// shadow feelers. `distance` is +infinity for directional lights.
struct LightSample {
  glm::vec3 to_light;
  float distance;
};

inline LightSample sample_light(const PreparedLight& light, const glm::vec3& p) {
  if (light.kind == PreparedLight::Kind::directional)
    return {-light.direction, std::numeric_limits<float>::infinity()};
  const glm::vec3 d = light.position - p;
  const float len = glm::length(d);
  return {len > 0.0f ? d / len : glm::vec3(0.0f, 0.0f, 1.0f), len};
}

// The spotlight factor of OpenGL 2.1 eq. 2.5: 0 outside the cone,
// max(-L.D, 0)^exponent inside; 1 for other lights.
inline float spot_factor(const PreparedLight& light, const glm::vec3& to_light) {
  if (light.kind != PreparedLight::Kind::spot) return 1.0f;
  const float c = -glm::dot(to_light, light.direction);
  if (c < light.cos_cutoff) return 0.0f;
  return light.exponent == 0.0f ? 1.0f : std::pow(std::max(c, 0.0f), light.exponent);
}

// Phong's model as the seed writes it, per channel j:
//   Ij = Iaj kdj + sum over lights Ipj (kdj cos(phi)/d + ksj cos^n(theta))
// with cos(phi) = N.L, R the reflection of L about N, cos(theta) = max(R.V, 0),
// no contribution where N.L <= 0, d the distance for `linear` falloff, else 1.
// Spotlights scale Ip by the OpenGL spot factor (the seed's model has no cone).
class PhongModel {
 public:
  explicit PhongModel(Rgb ambient) : ambient_(ambient) {}

  // Ia kd: the only term no shadow blocks.
  Rgb unshadowed(const std::vector<PreparedLight>&, const SurfacePoint&, const Material& m) const {
    return ambient_ * m.kd;
  }

  Rgb direct(const PreparedLight& light, const SurfacePoint& p, const Material& m) const {
    const LightSample s = sample_light(light, p.position);
    const float n_dot_l = glm::dot(p.normal, s.to_light);
    if (n_dot_l <= 0.0f) return Rgb(0.0f);
    const float spot = spot_factor(light, s.to_light);
    if (spot == 0.0f) return Rgb(0.0f);
    const float d = light.linear_falloff && std::isfinite(s.distance) ? std::max(s.distance, 1e-6f) : 1.0f;
    const glm::vec3 r = 2.0f * n_dot_l * p.normal - s.to_light;
    const float cos_theta = std::max(glm::dot(r, p.to_eye), 0.0f);
    const float spec = std::pow(cos_theta, m.n);
    return spot * light.color * (m.kd * (n_dot_l / d) + m.ks * spec);
  }

 private:
  Rgb ambient_;
};

// OpenGL 2.1 section 2.14.1, equation 2.4 (lighting), for one side:
//   c = e + a_cm a_cs + sum_i att_i spot_i (a_cm a_cli + (n.L) d_cm d_cli
//                                             + f_i (n.h)^s s_cm s_cli)
// with f_i = 1 where n.L > 0, h the normalized L + eye direction (Blinn's
// half vector); the eye direction is (0,0,1) in eye space (the camera's
// backward axis) unless local_viewer is on, when it is the direction to the
// eye-space origin: the camera position, even for an orthographic projection
// (OpenGL 2.1 section 2.14.1 defines it in eye coordinates, whatever the
// projection).
class OpenGLModel {
 public:
  OpenGLModel(Rgb global_ambient, bool local_viewer, glm::vec3 camera_backward, glm::vec3 camera_position)
      : global_ambient_(global_ambient),
        local_viewer_(local_viewer),
        camera_backward_(camera_backward),
        camera_position_(camera_position) {}


  // att * spot: OpenGL 2.1 eq. 2.4's attenuation (positional lights only) and eq. 2.5.
  static float light_scale(const PreparedLight& light, const LightSample& s) {
    float att = 1.0f;
    if (light.kind != PreparedLight::Kind::directional) {
      const glm::vec3& k = light.attenuation;
      att = 1.0f / (k.x + k.y * s.distance + k.z * s.distance * s.distance);
    }
    return att * spot_factor(light, s.to_light);
  }

  // Emission, the global ambient term and every light's ambient term
  // (att spot a_cm a_cli): the part no shadow blocks.
  Rgb unshadowed(const std::vector<PreparedLight>& lights, const SurfacePoint& p, const Material& m) const {
    const Rgb ka = m.ambient_reflectivity();
    Rgb sum = m.emission + ka * global_ambient_;
    for (const PreparedLight& light : lights) {
      if (light.ambient == Rgb(0.0f)) continue;
      sum += light_scale(light, sample_light(light, p.position)) * ka * light.ambient;
    }
    return sum;
  }

  // Diffuse and specular of one light: the part a shadow feeler can block.
  Rgb direct(const PreparedLight& light, const SurfacePoint& p, const Material& m) const {
    const LightSample s = sample_light(light, p.position);
    const float n_dot_l = glm::dot(p.normal, s.to_light);
    if (n_dot_l <= 0.0f) return Rgb(0.0f);
    const float scale = light_scale(light, s);
    if (scale == 0.0f) return Rgb(0.0f);
    const glm::vec3 eye = local_viewer_ ? local_eye_direction(p.position) : camera_backward_;
    const glm::vec3 h = glm::normalize(s.to_light + eye);
    const float n_dot_h = std::max(glm::dot(p.normal, h), 0.0f);
    const float spec = std::pow(n_dot_h, m.n);
    return scale * (n_dot_l * m.kd * light.diffuse + spec * m.ks * light.specular);
  }

 private:
  glm::vec3 local_eye_direction(const glm::vec3& position) const {
    const glm::vec3 d = camera_position_ - position;
    const float len = glm::length(d);
    return len > 0.0f ? d / len : camera_backward_;
  }

  Rgb global_ambient_;
  bool local_viewer_;
  glm::vec3 camera_backward_;
  glm::vec3 camera_position_;
};

using IlluminationModel = std::variant<PhongModel, OpenGLModel>;

// The lights and model of one render, prepared from a Scene.
class Illumination {
 public:
  explicit Illumination(const Scene& scene);

  const std::vector<PreparedLight>& lights() const { return lights_; }
  const IlluminationModel& model() const { return model_; }
  Model model_kind() const { return kind_; }

  // Whether a back face is lit with its normal reversed towards the viewer:
  // always for Phong's model (as POV-Ray does), only with two_sided for the
  // OpenGL model (GL_LIGHT_MODEL_TWO_SIDE); otherwise with the front normal.
  bool reverses_back_faces() const { return reverses_back_faces_; }

  // The part of the illumination no shadow can block: Phong's Ia kd; OpenGL's
  // emission, global ambient and every light's ambient term.
  Rgb unshadowed(const SurfacePoint& p, const Material& m) const;
  // Light i's diffuse and specular contribution, as if unobstructed.
  Rgb direct(std::size_t i, const SurfacePoint& p, const Material& m) const;
  // unshadowed + every light's direct term; not clamped.
  Rgb shade(const SurfacePoint& p, const Material& m) const;

 private:
  std::vector<PreparedLight> lights_;
  IlluminationModel model_;
  Model kind_;
  bool reverses_back_faces_;
};

// World-space lights: eye_space ones carried through the camera's transform.
std::vector<PreparedLight> prepare_lights(const Scene& scene);

}  // namespace illum
