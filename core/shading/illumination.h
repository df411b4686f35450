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

  bool operator==(const PreparedLight&) const = default;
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

// One light's direct term at a point with the material left out: what the
// model computes from the geometry (directions, distance, cone) before kd, ks
// and n enter. Renderers that keep these per sample (the rasterizer's Phong
// re-shade) answer a material edit without touching the geometry again;
// every renderer goes through them, so kept and fresh give the same bits.
struct LightFactors {
  float diffuse = 0.0f;         // multiplies kd and the light's diffuse colour
  float specular_scale = 0.0f;  // multiplies ks, the light's specular colour and base^n; 0: no term
  float specular_base = 0.0f;   // in [0, 1]: raised to the material's n
};

// The render passes' terms (core/base/render_passes.h) of the model's
// colour, each from its own part of the model's formula rather than as the
// rest of a sum, so that a pass is what the image of that term alone gives.
// One light's direct term (the part a shadow feeler can block):
struct DirectTerms {
  Rgb diffuse{0.0f};
  Rgb specular{0.0f};
};
// The part no shadow blocks: the material's emission and the ambient rest.
struct UnshadowedTerms {
  Rgb emission{0.0f};
  Rgb ambient{0.0f};
};
// A point's whole local colour: unshadowed + every light's direct term.
struct LocalTerms {
  Rgb emission{0.0f}, ambient{0.0f}, diffuse{0.0f}, specular{0.0f};
};

// specular_scale * specular_base^n, the factor ks is multiplied by. Without
// a specular colour the power is skipped: ks * it would be +0 anyway (the
// base is in [0, 1] and n finite), and most matte samples save a pow.
inline float specular_power(const LightFactors& f, const Material& m) {
  if (m.ks == Rgb(0.0f)) return 0.0f;
  return f.specular_scale * std::pow(f.specular_base, m.n);
}

// Phong's model as the seed writes it, per channel j:
//   Ij = Iaj kdj + sum over lights Ipj (kdj cos(phi)/d + ksj cos^n(theta))
// with cos(phi) = N.L, R the reflection of L about N, cos(theta) = max(R.V, 0),
// no contribution where N.L <= 0, d the distance for `linear` falloff, else 1.
// Spotlights scale Ip by the OpenGL spot factor (the seed's model has no cone).
class PhongModel {
 public:
  explicit PhongModel(Rgb ambient) : ambient_(ambient) {}

  // Phong's model has no per-light ambient term (see OpenGLModel).
  bool has_light_ambient(const std::vector<PreparedLight>&) const { return false; }
  Rgb light_ambient(const std::vector<PreparedLight>&, const glm::vec3&) const { return Rgb(0.0f); }
  // Ia kd: the only term no shadow blocks.
  Rgb unshadowed_from(const Rgb&, const Material& m) const { return ambient_ * m.kd; }
  Rgb unshadowed(const std::vector<PreparedLight>&, const SurfacePoint&, const Material& m) const {
    return unshadowed_from(Rgb(0.0f), m);
  }

  // spot cos(phi)/d, spot and cos(theta).
  LightFactors light_factors(const PreparedLight& light, const SurfacePoint& p) const {
    const LightSample s = sample_light(light, p.position);
    const float n_dot_l = glm::dot(p.normal, s.to_light);
    if (n_dot_l <= 0.0f) return {};
    const float spot = spot_factor(light, s.to_light);
    if (spot == 0.0f) return {};
    const float d = light.linear_falloff && std::isfinite(s.distance) ? std::max(s.distance, 1e-6f) : 1.0f;
    const glm::vec3 r = 2.0f * n_dot_l * p.normal - s.to_light;
    const float cos_theta = std::max(glm::dot(r, p.to_eye), 0.0f);
    return {spot * (n_dot_l / d), spot, cos_theta};
  }

  Rgb direct_from(const LightFactors& f, const PreparedLight& light, const Material& m) const {
    if (f.specular_scale == 0.0f) return Rgb(0.0f);
    return direct_with(f, specular_power(f, m), light, m);
  }
  // direct_from with specular_power(f, m) given (f.specular_scale != 0).
  Rgb direct_with(const LightFactors& f, float power, const PreparedLight& light, const Material& m) const {
    return light.color * (m.kd * f.diffuse + m.ks * power);
  }

  Rgb direct(const PreparedLight& light, const SurfacePoint& p, const Material& m) const {
    return direct_from(light_factors(light, p), light, m);
  }

  // The passes' terms: the seed's Ip kd cos(phi)/d and Ip ks cos^n(theta),
  // Ia kd and no emission. direct_with's one product Ip (a + b) becomes
  // Ip a + Ip b here, so the two sum to it to float rounding (the image
  // keeps its own bits).
  DirectTerms direct_terms_with(const LightFactors& f, float power, const PreparedLight& light,
                                const Material& m) const {
    return {light.color * (m.kd * f.diffuse), light.color * (m.ks * power)};
  }
  UnshadowedTerms unshadowed_terms(const std::vector<PreparedLight>& lights, const SurfacePoint& p,
                                   const Material& m) const {
    return {Rgb(0.0f), unshadowed(lights, p, m)};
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

  bool has_light_ambient(const std::vector<PreparedLight>& lights) const {
    for (const PreparedLight& light : lights)
      if (light.ambient != Rgb(0.0f)) return true;
    return false;
  }
  // sum_i att_i spot_i a_cli: the lights' ambient terms without a_cm.
  Rgb light_ambient(const std::vector<PreparedLight>& lights, const glm::vec3& position) const {
    Rgb sum(0.0f);
    for (const PreparedLight& light : lights) {
      if (light.ambient == Rgb(0.0f)) continue;
      sum += light_scale(light, sample_light(light, position)) * light.ambient;
    }
    return sum;
  }
  // Emission, the global ambient term and every light's ambient term: the
  // part no shadow blocks, from light_ambient's sum.
  Rgb unshadowed_from(const Rgb& light_ambient, const Material& m) const {
    const Rgb ka = m.ambient_reflectivity();
    return m.emission + ka * global_ambient_ + ka * light_ambient;
  }
  Rgb unshadowed(const std::vector<PreparedLight>& lights, const SurfacePoint& p, const Material& m) const {
    return unshadowed_from(light_ambient(lights, p.position), m);
  }

  // att spot (n.L), att spot and n.h.
  LightFactors light_factors(const PreparedLight& light, const SurfacePoint& p) const {
    const LightSample s = sample_light(light, p.position);
    const float n_dot_l = glm::dot(p.normal, s.to_light);
    if (n_dot_l <= 0.0f) return {};
    const float scale = light_scale(light, s);
    if (scale == 0.0f) return {};
    const glm::vec3 eye = local_viewer_ ? local_eye_direction(p.position) : camera_backward_;
    const glm::vec3 h = glm::normalize(s.to_light + eye);
    const float n_dot_h = std::max(glm::dot(p.normal, h), 0.0f);
    return {scale * n_dot_l, scale, n_dot_h};
  }

  // Diffuse and specular of one light: the part a shadow feeler can block.
  Rgb direct_from(const LightFactors& f, const PreparedLight& light, const Material& m) const {
    if (f.specular_scale == 0.0f) return Rgb(0.0f);
    return direct_with(f, specular_power(f, m), light, m);
  }
  // direct_from with specular_power(f, m) given (f.specular_scale != 0):
  // the sum of the passes' two terms, in the equation's order.
  Rgb direct_with(const LightFactors& f, float power, const PreparedLight& light, const Material& m) const {
    const DirectTerms t = direct_terms_with(f, power, light, m);
    return t.diffuse + t.specular;
  }
  // Eq. 2.4's att spot (n.L) d_cm d_cli and att spot f (n.h)^s s_cm s_cli.
  DirectTerms direct_terms_with(const LightFactors& f, float power, const PreparedLight& light,
                                const Material& m) const {
    return {f.diffuse * m.kd * light.diffuse, power * m.ks * light.specular};
  }

  Rgb direct(const PreparedLight& light, const SurfacePoint& p, const Material& m) const {
    return direct_from(light_factors(light, p), light, m);
  }

  // e, and a_cm a_cs + sum_i att_i spot_i a_cm a_cli: unshadowed's terms
  // (their sum is unshadowed to float rounding: it adds e first).
  UnshadowedTerms unshadowed_terms(const std::vector<PreparedLight>& lights, const SurfacePoint& p,
                                   const Material& m) const {
    const Rgb ka = m.ambient_reflectivity();
    return {m.emission, ka * global_ambient_ + ka * light_ambient(lights, p.position)};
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

// A model's whole colour at a point: unshadowed + every light's direct term,
// not clamped. A template so per-sample loops that took the model out of the
// variant once do not dispatch again.
template <class M>
inline Rgb shade_point(const M& model, const std::vector<PreparedLight>& lights, const SurfacePoint& p,
                       const Material& m) {
  Rgb sum = model.unshadowed(lights, p, m);
  for (const PreparedLight& light : lights) sum += model.direct(light, p, m);
  return sum;
}

// One light's direct term at a point as the passes' terms: what
// model.direct adds, split (DirectTerms).
template <class M>
inline DirectTerms direct_terms(const M& model, const PreparedLight& light, const SurfacePoint& p,
                                const Material& m) {
  const LightFactors f = model.light_factors(light, p);
  if (f.specular_scale == 0.0f) return {};
  return model.direct_terms_with(f, specular_power(f, m), light, m);
}

// shade_point's colour as the passes' terms; they sum to it to float
// rounding (and each is what shade_point gives with the other terms off).
template <class M>
inline LocalTerms local_terms(const M& model, const std::vector<PreparedLight>& lights, const SurfacePoint& p,
                              const Material& m) {
  const UnshadowedTerms u = model.unshadowed_terms(lights, p, m);
  LocalTerms t{u.emission, u.ambient, Rgb(0.0f), Rgb(0.0f)};
  for (const PreparedLight& light : lights) {
    const DirectTerms d = direct_terms(model, light, p, m);
    t.diffuse += d.diffuse;
    t.specular += d.specular;
  }
  return t;
}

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

  // For render passes (core/base/render_passes.h): light i's direct term
  // exactly as direct() gives it (the image's), and as the passes' terms
  // (the model's direct_terms_with), from one evaluation of its factors.
  struct LightTerms {
    Rgb direct{0.0f};
    DirectTerms terms;
  };
  LightTerms light_terms(std::size_t i, const SurfacePoint& p, const Material& m) const;
  // unshadowed() as the passes' terms.
  UnshadowedTerms unshadowed_terms(const SurfacePoint& p, const Material& m) const;

 private:
  std::vector<PreparedLight> lights_;
  IlluminationModel model_;
  Model kind_;
  bool reverses_back_faces_;
};

// World-space lights: eye_space ones carried through the camera's transform.
std::vector<PreparedLight> prepare_lights(const Scene& scene);

}  // namespace illum
