#include "povray_compare/sdl_writer.h"

#include <algorithm>
#include <cmath>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <map>
#include <sstream>
#include <unordered_map>

#include "core/geometry/camera_model.h"
#include "core/geometry/sample_grid.h"
#include "core/raytrace/optics.h"
#include "core/shading/illumination.h"
#include "core/util/error.h"
#include "povray_compare/pov_text.h"

namespace illum::pov {
namespace {

// POV-Ray multiplies ambient and emission by the pigment, so the OpenGL
// model's ka and emission are written divided by kd; a zero channel would
// divide by zero (issue 6: 1e-6 for zero channels).
constexpr float kTinyPigment = 1e-6f;
constexpr double kPi = 3.14159265358979323846;

Rgb pigment_of(const Rgb& kd) { return glm::max(kd, Rgb(kTinyPigment)); }

bool channels_equal(const Rgb& c) {
  return std::max({c.r, c.g, c.b}) - std::min({c.r, c.g, c.b}) <= 1e-6f;
}
float channel_mean(const Rgb& c) { return (c.r + c.g + c.b) / 3.0f; }

std::string index_path(const char* array, std::size_t i) {
  return std::string(array) + "[" + std::to_string(i) + "]";
}

void check_file_name(const std::string& name, const char* what) {
  const bool ok = !name.empty() && name.size() < 200 && std::all_of(name.begin(), name.end(), [](char c) {
                    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                           c == '_' || c == '.' || c == '+' || c == '-';
                  });
  if (!ok || name[0] == '-' || name[0] == '+')
    throw Error(Status::invalid_argument, what,
                "\"" + comment_text(name) +
                    "\" cannot be named in a POV-Ray ini file: use letters, digits and _ . + - only");
}

// The colour of item `index` in the id pass: three base-6 digits, each
// channel in {1/6, ..., 1}, so that neighbours differ by at least 1/6 in a
// channel and nothing is black like the background.
Rgb id_colour(std::size_t index) {
  const std::size_t j = index % 216;
  return Rgb(static_cast<float>(j % 6 + 1), static_cast<float>(j / 6 % 6 + 1), static_cast<float>(j / 36 + 1)) /
         6.0f;
}

// One POV-Ray light_source. fade_distance > 0 turns on POV-Ray's
// attenuation 2 / (1 + (d / fade_distance)^fade_power).
struct PovLight {
  PreparedLight::Kind kind = PreparedLight::Kind::point;
  glm::dvec3 position{0.0}, point_at{0.0};
  glm::dvec3 colour{1.0};
  double cutoff_degrees = 0.0, tightness = 0.0;
  double fade_distance = 0.0, fade_power = 0.0;
  // area_light: axes and samples per axis (0: a point light).
  glm::dvec3 area_u{0.0}, area_v{0.0};
  int area_samples = 0;
};

// Whether the export writes instances as world-space copies: baked raster
// shading (flat, Gouraud) lights every copy's vertices on their own.
bool flattens_instances(const Scene& scene) {
  return scene.render.method == Method::raster && scene.render.shading != Shading::phong;
}

class SdlBuilder {
 public:
  SdlBuilder(const Scene& scene, const SceneGeometry& geometry, const ExportOptions& options, SdlExport& out)
      : scene_(scene),
        // Baked raster colours are lit per instance: those instances are
        // written as copies of their shared mesh, in world space, the
        // geometry the rasterizer shades bit for bit. Otherwise each shared
        // mesh is declared once in object space and placed per instance
        // (issue 15, instances()).
        geometry_(flattens_instances(scene) ? geometry.flattened() : geometry),
        options_(options),
        out_(out),
        lights_(prepare_lights(scene)),
        id_pass_(options.pass == Pass::id),
        raster_(scene.render.method == Method::raster),
        raytrace_(scene.render.method == Method::raytrace),
        radiosity_(scene.render.method == Method::radiosity),
        baked_(raster_ && scene.render.shading != Shading::phong),
        opengl_(scene.render.model == Model::opengl) {
    const glm::vec3 extent = geometry.bounds_max - geometry.bounds_min;
    centre_ = glm::dvec3(geometry.bounds_min + geometry.bounds_max) * 0.5;
    radius_ = 0.5 * glm::length(glm::dvec3(extent)) + 1.0;
    for (std::size_t t = 0; t < geometry_.triangles.size(); ++t) used_materials_.push_back(geometry_.triangle_material[t]);
    for (const InstanceGeometry& i : geometry_.instances)
      for (std::uint32_t slot : geometry_.meshes[i.mesh].triangle_slot) used_materials_.push_back(i.materials[slot]);
    std::sort(used_materials_.begin(), used_materials_.end());
    used_materials_.erase(std::unique(used_materials_.begin(), used_materials_.end()), used_materials_.end());
  }

  void build() {
    header();
    global_settings();
    camera();
    // Baked raster shading needs no lights, nor does the id pass of a method
    // whose lighting has no sharp edges.
    if (!baked_ && !(radiosity_ && id_pass_)) lights();
    if (!id_pass_ && !baked_) textures();
    meshes();
    notes();
  }

 private:
  // Gives the nearest equivalent a name, or refuses it under --strict.
  void approximate(const std::string& where, const std::string& what) {
    if (options_.strict)
      throw Error(Status::unsupported, where,
                  "POV-Ray cannot represent this exactly (" + what + "); drop --strict to export the nearest equivalent");
    for (const Approximation& a : out_.approximations)
      if (a.where == where && a.what == what) return;
    out_.approximations.push_back({where, what});
  }

  // Whether the image shows term `p`: always, unless one pass is drawn alone.
  bool shows(illum::Pass p) const { return !options_.only || *options_.only == p; }

  bool any_specular() const {
    if (baked_ || radiosity_ || !shows(illum::Pass::specular)) return false;
    for (std::uint32_t m : used_materials_)
      if (scene_.materials[m].ks != Rgb(0.0f)) return true;
    return false;
  }

  void header() {
    std::ostringstream s;
    s << "// Written by illum (povray_compare) for POV-Ray 3.7: "
      << (id_pass_ ? "the silhouette (id) pass of " : "") << "method " << method_name(scene_.render.method)
      << ", model " << model_name(scene_.render.model) << ", shading " << shading_name(scene_.render.shading)
      << ".\n// Render it with the ini file written beside it (antialiasing off, gamma 1, 16-bit PNG).\n"
      << "#version 3.7;\n\n";
    sdl_ += s.str();
  }

  void global_settings() {
    Rgb ambient(0.0f);
    if (!id_pass_ && !baked_ && !radiosity_ && shows(illum::Pass::ambient)) {
      ambient = scene_.ambient;
      if (opengl_) {
        // OpenGL adds every light's ambient term a_cm a_cli; POV-Ray has one
        // ambient_light, which neither attenuation nor a spot cone scales.
        for (std::size_t i = 0; i < lights_.size(); ++i) {
          const PreparedLight& l = lights_[i];
          if (l.ambient == Rgb(0.0f)) continue;
          ambient += l.ambient;
          const bool scaled = l.kind == PreparedLight::Kind::spot ||
                              (l.kind == PreparedLight::Kind::point && l.attenuation != glm::vec3(1.0f, 0.0f, 0.0f));
          if (scaled)
            approximate(index_path("lights", i) + ".ambient",
                        "added to POV-Ray's ambient_light without the light's attenuation and spot factor");
        }
      }
    }
    // A ray cut off at the depth limit returns black, as ours does: no
    // adaptive bailout, and POV-Ray counts the eye ray as level 1.
    const int trace_level = raytrace_ ? scene_.render.max_depth + 1 : (radiosity_ ? 5 : 1);
    sdl_ += "global_settings {\n  assumed_gamma 1.0\n  max_trace_level " + std::to_string(trace_level) +
            "\n  adc_bailout 0\n  ambient_light rgb " + vec3(ambient) + "\n";
    if (radiosity_ && !id_pass_) {
      // Issue 6: high-quality irradiance caching, with recursion_limit the
      // number of bounces (ours solves B = E + M B to convergence). The
      // issue's error_bound 0.1 / nearest_count 20 take minutes for a
      // 256x256 Cornell box; 0.5 / 10 with count 1000 stay at the percent
      // level in a tenth of the time.
      sdl_ +=
          "  radiosity {\n    pretrace_start 0.08\n    pretrace_end 0.01\n    count 1000\n"
          "    nearest_count 10\n    error_bound 0.5\n    low_error_factor 0.5\n    recursion_limit 3\n"
          "    gray_threshold 0\n    minimum_reuse 0.015\n    brightness 1\n    adc_bailout 0.0001\n"
          "    always_sample off\n  }\n";
    }
    sdl_ += "}\n\n";
    const bool black = id_pass_ || !shows(illum::Pass::background);
    sdl_ += "background { rgb " + vec3(black ? Rgb(0.0f) : scene_.background) + " }\n\n";
  }

  // The rasterizer clips at the near and far planes; POV-Ray does not.
  void check_clipping(const glm::dvec3& location, const glm::dvec3& forward) {
    if (!raster_ || id_pass_) return;
    const Camera& c = scene_.camera;
    auto outside = [&](const glm::vec3& p) {
      const double depth = glm::dot(glm::dvec3(p) - location, forward);
      return (depth > 0.0 && depth < c.near) || depth > c.far;
    };
    bool clipped = std::any_of(geometry_.positions.begin(), geometry_.positions.end(), outside);
    for (const InstanceGeometry& i : geometry_.instances)
      for (const glm::vec3& p : geometry_.meshes[i.mesh].positions) clipped = clipped || outside(i.placement.position(p));
    if (clipped)
      approximate("camera.near", "geometry lies outside [near, far], where the rasterizer clips it; POV-Ray shows it");
  }

  void camera() {
    const Camera& c = scene_.camera;
    const glm::dmat4 m(c.world_from_camera);
    const glm::dvec3 location(m[3]);
    const glm::dvec3 forward = -glm::normalize(glm::dvec3(m[2]));
    const glm::dvec3 up = glm::normalize(glm::dvec3(m[1]));
    const glm::dvec3 right = glm::cross(forward, up);
    check_clipping(location, forward);
    const double aspect = static_cast<double>(c.width) / static_cast<double>(c.height);
    // POV-Ray's ray through screen position (x, y) in [-0.5, 0.5]^2 is
    // direction + x right + y up; its default right is 1.33, not 4/3.
    std::string s = "camera {\n";
    if (c.projection == Camera::Projection::orthographic) {
      s += "  orthographic\n  location " + vec3(location) + "\n  direction " + vec3(forward) + "\n  right " +
           vec3(right * (c.ortho_height * aspect)) + "\n  up " + vec3(up * static_cast<double>(c.ortho_height)) +
           "\n";
    } else {
      const double focal = 0.5 / std::tan(glm::radians(static_cast<double>(c.fov_y)) * 0.5);
      s += "  perspective\n  location " + vec3(location) + "\n  direction " + vec3(forward * focal) + "\n  right " +
           vec3(right * aspect) + "\n  up " + vec3(up) + "\n";
    }
    sdl_ += s + "}\n\n";
  }

  // POV-Ray's area_light places n x n lights from -axis/2 to +axis/2 in
  // steps of axis/(n - 1), corners included (no jitter). Axes shortened by
  // (n - 1)/n put them on the centres of our n x n cells of the rectangle
  // exactly. It does not average them equally: TraceAreaLightSubsetShadowRay
  // (POV-Ray 3.7 trace.cpp) averages the four corners of the grid and, at
  // the default adaptive level, splits it into four halves rounding the
  // middle row and column to both sides, recursively: equal weights only for
  // n a power of two (n = 5: 1, 2, 2, 2, 1 / 8 per axis), our mean otherwise.
  // POV-Ray's `circular` disk is its own map of the grid, not Shirley's.
  void area_light(const LightArea& area, const std::string& path, PovLight& l) {
    const int n = scene_.render.area_samples;
    if (n < 2) return;  // one sample: the centre, a point light
    const double shrink = static_cast<double>(n - 1) / n;
    l.area_u = glm::dvec3(area.u) * shrink;
    l.area_v = glm::dvec3(area.v) * shrink;
    l.area_samples = n;
    if ((n & (n - 1)) != 0)
      approximate("render.area_samples", "POV-Ray weights its area_light grid by recursive quartering: equally only "
                                         "for a power-of-two grid (2, 4, 8, 16, ...), not " + std::to_string(n));
    if (area.shape == LightArea::Shape::disk)
      approximate(path + ".area", "a disk light is exported as the rectangle around it (POV-Ray's circular area "
                                  "light maps the grid onto the disk differently)");
  }

  void write_light(const PovLight& l, const std::string& comment) {
    std::string s = "light_source {  // " + comment + "\n  " + vec3(l.position) + ", rgb " + vec3(l.colour) + "\n";
    if (l.kind == PreparedLight::Kind::spot) {
      // radius = falloff = cutoff: POV-Ray's spot factor is then
      // cos^tightness inside the cone and 0 outside, OpenGL 2.1 eq. 2.5.
      s += "  spotlight\n  point_at " + vec3(l.point_at) + "\n  radius " + number(l.cutoff_degrees) +
           "\n  falloff " + number(l.cutoff_degrees) + "\n  tightness " + number(l.tightness) + "\n";
    } else if (l.kind == PreparedLight::Kind::directional) {
      s += "  parallel\n  point_at " + vec3(l.point_at) + "\n";
    }
    if (l.fade_distance > 0.0)
      s += "  fade_distance " + number(l.fade_distance) + "\n  fade_power " + number(l.fade_power) + "\n";
    if (l.area_samples > 1)
      s += "  area_light " + vec3(l.area_u) + ", " + vec3(l.area_v) + ", " + std::to_string(l.area_samples) + ", " +
           std::to_string(l.area_samples) + "\n";
    sdl_ += s + "}\n";
  }

  // The smallest distance the fade mapping uses where an exact mapping
  // would need 0: relative to the scene's size, so the error it causes
  // (about eps/d) stays far below one grey level.
  double tiny_distance() const { return 1e-7 * radius_; }

  void lights() {
    const bool specular = any_specular();
    for (std::size_t i = 0; i < lights_.size(); ++i) {
      const PreparedLight& pl = lights_[i];
      const Light& light = scene_.lights[i];
      const std::string path = index_path("lights", i);
      PovLight base;
      base.kind = pl.kind;
      if (pl.kind == PreparedLight::Kind::directional) {
        // A parallel light's shadow rays end at the plane through its
        // location: put it outside the scene's bounding sphere.
        base.position = centre_ - glm::dvec3(pl.direction) * (2.0 * radius_);
        base.point_at = base.position + glm::dvec3(pl.direction);
      } else {
        base.position = glm::dvec3(pl.position);
        base.point_at = base.position + glm::dvec3(pl.direction);
      }
      if (const auto* spot = std::get_if<SpotLight>(&light.kind)) {
        base.cutoff_degrees = spot->cutoff;
        base.tightness = spot->exponent;
      }
      if (light.area && raytrace_) area_light(*light.area, path, base);
      const std::string comment = "light " + std::to_string(i);
      if (id_pass_) {
        base.colour = glm::dvec3(1.0 / static_cast<double>(lights_.size()));
        base.tightness = 0.0;
        write_light(base, comment);
        continue;
      }
      if (!opengl_) {
        base.colour = glm::dvec3(pl.color);
        if (pl.linear_falloff && pl.kind != PreparedLight::Kind::directional) {
          // Phong's 1/d: 2/(1 + d/e) scaled by 1/(2e) is 1/(d + e).
          const double e = tiny_distance();
          base.colour /= 2.0 * e;
          base.fade_distance = e;
          base.fade_power = 1.0;
          if (specular)
            approximate(path + ".falloff",
                        "POV-Ray's fade divides the highlight by d as well, Phong's model only the diffuse term");
        }
        write_light(base, comment);
        continue;
      }
      base.colour = glm::dvec3(pl.diffuse);
      if (specular && pl.specular != pl.diffuse)
        approximate(path + ".specular", "POV-Ray lights have one colour: the diffuse colour lights the highlights too");
      if (pl.kind == PreparedLight::Kind::directional || pl.attenuation == glm::vec3(1.0f, 0.0f, 0.0f)) {
        write_light(base, comment);
        continue;
      }
      write_attenuated(base, glm::dvec3(pl.attenuation), path, comment);
    }
    sdl_ += "\n";
  }

  // OpenGL's 1/(kc + kl d + kq d^2) through POV-Ray's fade (issue 6):
  //   kc + kl d:        fade_power 1, fade_distance kc/kl, colour/(2 kc);
  //   kc + kq d^2:      fade_power 2, fade_distance sqrt(kc/kq), colour/(2 kc);
  //   all three:        kq (d + a)(d + b) with a, b the roots of
  //                     kq r^2 - kl r + kc, and 1/((d+a)(d+b)) =
  //                     (1/(d+a) - 1/(d+b)) / (b - a): two co-located
  //                     linear lights of opposite sign.
  void write_attenuated(PovLight base, const glm::dvec3& k, const std::string& path, const std::string& comment) {
    const double kc = k.x, kl = k.y, kq = k.z;
    const double eps = tiny_distance();
    const glm::dvec3 colour = base.colour;
    auto linear = [&](double a, double scale, const std::string& suffix) {
      // scale / (d + a) = scale/(2a) * 2/(1 + d/a)
      const double fd = std::max(a, eps);
      PovLight l = base;
      l.colour = colour * (scale / (2.0 * fd));
      l.fade_distance = fd;
      l.fade_power = 1.0;
      write_light(l, comment + suffix);
    };
    if (kl == 0.0 && kq == 0.0) {
      base.colour = colour / kc;
      write_light(base, comment);
    } else if (kq == 0.0) {
      linear(kc / kl, 1.0 / kl, "");
    } else if (kl == 0.0) {
      const double fd = std::max(std::sqrt(kc / kq), eps);
      base.colour = colour / (2.0 * kq * fd * fd);
      base.fade_distance = fd;
      base.fade_power = 2.0;
      write_light(base, comment);
    } else {
      const double disc = kl * kl - 4.0 * kq * kc;
      if (disc < 0.0) {
        // Complex roots: keep the constant and quadratic terms exactly and
        // fold kl into them at the scene's typical distance.
        approximate(path + ".attenuation",
                    "kc + kl d + kq d^2 has complex roots; POV-Ray gets kc + kq' d^2 with kq' = kq + kl / D at the "
                    "light's distance D from the scene's centre");
        const double dist = std::max(glm::length(base.position - centre_), eps);
        const double kq2 = kq + kl / dist;
        const double fd = std::max(std::sqrt(kc / kq2), eps);
        base.colour = colour / (2.0 * kq2 * fd * fd);
        base.fade_distance = fd;
        base.fade_power = 2.0;
        write_light(base, comment);
        return;
      }
      const double root = std::sqrt(disc);
      // Roots of kq r^2 - kl r + kc, both >= 0; the smaller by Vieta's
      // formula to avoid cancellation.
      const double b = (kl + root) / (2.0 * kq);
      double a = kc / (kq * b);
      double bb = b;
      if (bb - a < 1e-2 * bb) {
        // A double root (kl^2 = 4 kq kc): 1/(d+a)^2 is no sum of POV-Ray
        // fades; split it into a +- 1% (error below 1e-4 relative).
        const double mid = 0.5 * (a + bb);
        a = mid * 0.995;
        bb = mid * 1.005;
        out_.notes.push_back(path + ".attenuation has a double root: exported as two lights with roots 0.5% apart "
                                    "(relative error below 1e-4)");
      }
      const double scale = 1.0 / (kq * (bb - a));
      linear(a, scale, " (attenuation, term 1 of 2)");
      linear(bb, -scale, " (attenuation, term 2 of 2)");
    }
  }

  // The reflection and transmission of a ray-traced material. `pigment`
  // comes in as the diffuse pigment; `transmit` and `filter` become the
  // pigment's transmit and filter channels.
  //
  // POV-Ray (3.7, trace.cpp) reflects `reflection { min, max fresnel on }`
  // with min + F (max - min) and, under conserve_energy, passes the pigment's
  // transmitted colour filter * colour + transmit times 1 - that
  // reflectance; past the critical angle it adds the reflected ray at weight
  // 1, unfiltered, instead of the transmitted one. Ours reflects
  // reflect + F transmit and transmits (1 - F) transmit tint (total
  // internal reflection: reflect + transmit, untinted). With min = reflect,
  // max = reflect + transmit and a transmitted colour of tint the two agree
  // for every F exactly when reflect + transmit = 1, and the transmitted
  // colour is `tint` only with filter 1 (opacity 0: no diffuse, ambient or
  // emission shown), so exact glass has kd = 0 (Principled glass does).
  std::string raytrace_finish(const Material& m, const std::string& path, Rgb& pigment, float& transmit) {
    std::string f;
    filter_ = 0.0f;
    const bool fresnel = m.fresnel && m.transmit > 0.0f;
    if (fresnel) {
      f += " reflection { rgb " + vec3(m.reflect) + ", rgb " + vec3(m.reflect + Rgb(m.transmit)) +
           " fresnel on } conserve_energy";
      if (!channels_equal(m.reflect) || std::abs(m.reflect.r + m.transmit - 1.0f) > 1e-6f)
        approximate(path + ".fresnel", "POV-Ray's conserve_energy transmits transmit (1 - reflect - F transmit), ours "
                                       "(1 - F) transmit: the same only when reflect + transmit = 1");
      // Shadow feelers: shadow_caster_texture and meshes() give them our
      // (1 - F) transmit tint at every crossing.
    } else if (m.reflect != Rgb(0.0f)) {
      // A coloured reflection exactly: POV-Ray's reflection colour is a
      // per-channel weight (its `metallic` keyword would add an angle
      // dependence of its own).
      f += " reflection { rgb " + vec3(m.reflect) + " }";
    }
    if (!(m.transmit > 0.0f)) return f;
    const bool shows_local = m.kd != Rgb(0.0f) || (opengl_ && (m.ambient_reflectivity() != Rgb(0.0f) ||
                                                               m.emission != Rgb(0.0f)));
    if (!shows_local) {
      // Opacity 0: the pigment colour only filters. The transmitted colour
      // is filter * colour + transmit.
      pigment = glm::max(m.tint, Rgb(kTinyPigment));
      filter_ = fresnel ? 1.0f : m.transmit;
      transmit = 0.0f;
      if (!fresnel && m.transmit < 1.0f)
        approximate(path + ".transmit", "POV-Ray's filter " + number(m.transmit) +
                                            " leaves an opacity that scales nothing here but a dark pigment");
      return f;
    }
    transmit = fresnel ? 1.0f : m.transmit;
    // POV-Ray scales the ambient and diffuse terms by 1 - transmit; ours
    // adds rho_tg I_xmit to the whole local term.
    if (transmit < 0.999f) {
      pigment = pigment / (1.0f - transmit);
    } else {
      approximate(path + ".transmit", "a surface that transmits everything shows no diffuse or ambient light in POV-Ray");
    }
    if (m.tint != Rgb(1.0f))
      approximate(path + ".tint", "the tint of transmitted light is not exported on a surface with a diffuse colour "
                                  "(POV-Ray's filter would tint by the diffuse colour)");
    return f;
  }

  // A coloured ks exactly (POV-Ray's phong and specular are one number, and
  // its `metallic` tints them by an empirical angle-dependent blend of its
  // own, trace.cpp ComputePhongColour): the texture gets a second layer on
  // top, a pure filter of colour ks / max(ks) that shows nothing itself.
  // POV-Ray 3.7 (trace.cpp ComputeLightedTexture) multiplies everything the
  // layer below lights (ambient, emission, diffuse, highlights) by the
  // filter colours of the layers above it, but not its reflection nor, with
  // no transmission, anything else; so the highlight is phong max(ks) x
  // that colour = ks, and the pigment below is divided by the colour to
  // keep the rest as it was. Not for transmitting or image-textured
  // materials (the filter would tint what they pass, and an image cannot be
  // divided): there POV-Ray takes the mean of the three channels.
  bool ks_filter_layer(const Material& m) const {
    return !radiosity_ && m.ks != Rgb(0.0f) && !channels_equal(m.ks) && !(m.transmit > 0.0f) && !m.kd_texture;
  }
  float highlight_weight(const Material& m) const {
    return ks_filter_layer(m) ? std::max({m.ks.r, m.ks.g, m.ks.b}) : channel_mean(m.ks);
  }
  Rgb ks_filter_colour(const Material& m) const {
    return glm::max(m.ks / highlight_weight(m), Rgb(kTinyPigment));
  }

  std::string material_finish(const Material& m, std::size_t index, Rgb& pigment, float& transmit) {
    const std::string path = index_path("materials", index);
    pigment = pigment_of(m.kd);
    transmit = 0.0f;
    filter_ = 0.0f;
    std::string f;
    if (radiosity_) {
      f = "ambient 0 diffuse 1 emission rgb " + vec3(m.emission / pigment);
      return f;
    }
    const bool highlight = m.ks != Rgb(0.0f) && shows(illum::Pass::specular);
    const std::string diffuse = shows(illum::Pass::diffuse) ? " diffuse 1" : " diffuse 0";
    if (opengl_) {
      f = (shows(illum::Pass::ambient) ? "ambient rgb " + vec3(m.ambient_reflectivity() / pigment) : "ambient 0") +
          diffuse;
      if (highlight) {
        // Blinn's half vector: POV-Ray's specular with exponent 1/roughness
        // (roughness 0 gives exponent 0).
        f += " specular " + number(highlight_weight(m)) + " roughness " + number(m.n > 0.0f ? 1.0 / m.n : 0.0);
        if (!scene_.render.local_viewer)
          approximate("render.local_viewer",
                      "POV-Ray's highlights always use the direction to the eye (the OpenGL local viewer)");
      }
      if (m.emission != Rgb(0.0f) && shows(illum::Pass::emission))
        f += " emission rgb " + vec3(m.emission / pigment);
    } else {
      f = (shows(illum::Pass::ambient) ? "ambient 1" : "ambient 0") + diffuse;
      if (highlight) f += " phong " + number(highlight_weight(m)) + " phong_size " + number(m.n);
    }
    if (highlight && !channels_equal(m.ks) && !ks_filter_layer(m))
      approximate(path + ".ks", "POV-Ray takes one specular value on a transmitting or image-textured surface: the "
                                "mean of the three channels");
    // Reflection and transmission are passes of their own: off when one
    // pass is drawn alone.
    if (raytrace_ && !options_.only) f += raytrace_finish(m, path, pigment, transmit);
    if (ks_filter_layer(m)) pigment = pigment / ks_filter_colour(m);
    return f;
  }

  // POV-Ray's image_map keyword for a file, by its extension ("" when
  // POV-Ray reads no such format).
  static std::string image_format(const std::string& file) {
    std::string ext = std::filesystem::path(file).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    const std::pair<const char*, const char*> formats[] = {
        {".png", "png"}, {".jpg", "jpeg"}, {".jpeg", "jpeg"}, {".tif", "tiff"}, {".tiff", "tiff"}, {".exr", "exr"},
        {".hdr", "hdr"}, {".tga", "tga"},  {".bmp", "bmp"},   {".gif", "gif"},  {".ppm", "ppm"}};
    for (const auto& [e, keyword] : formats)
      if (ext == e) return keyword;
    return "";
  }

  // The material's kd texture as a uv-mapped image_map: the image is the
  // pigment, so kd itself must be white (what the Blender exporter writes);
  // the file is copied beside the SDL as texture<k>.<ext>. Empty when it
  // cannot be exported (said as an approximation).
  std::string texture_pigment(const Material& m, std::uint32_t k) {
    const std::string path = index_path("materials", k);
    for (const auto& [key, slot] : {std::pair{"ks_texture", &m.ks_texture}, std::pair{"n_texture", &m.n_texture},
                                    std::pair{"emission_texture", &m.emission_texture}})
      if (*slot) approximate(path + "." + key, "POV-Ray's finish takes no image: the texture is left out");
    if (!m.kd_texture) return "";
    const TextureRef& t = *m.kd_texture;
    const std::string format = image_format(t.file);
    if (format.empty()) {
      approximate(path + ".kd_texture", "POV-Ray reads no image of this format: the texture is left out");
      return "";
    }
    if (m.kd != Rgb(1.0f)) approximate(path + ".kd", "POV-Ray cannot scale an image_map by kd: kd 1 is exported");
    if (m.transmit > 0.0f)
      approximate(path + ".kd_texture", "a transmitting textured surface is exported opaque in POV-Ray");
    if (t.wrap != TextureRef::Wrap::repeat)
      approximate(path + ".kd_texture.wrap", "POV-Ray's image_map repeats: exported as \"repeat\"");
    const std::string name = "texture" + std::to_string(k) + std::filesystem::path(t.file).extension().string();
    out_.files.push_back({name, t.file});
    textured_[k] = true;
    // gamma srgb decodes the sRGB curve as ours does; interpolate 2 is
    // bilinear between texel centres.
    return "uv_mapping image_map { " + format + " \"" + name + "\" gamma " +
           (t.color_space == TextureRef::ColorSpace::srgb ? "srgb" : "1.0") + " interpolate 2 }" +
           uv_transform_sdl(t);
  }

  // The texture's uv_transform M as a pigment transformation. POV-Ray
  // evaluates a transformed pattern at the inverse of its transformation
  // (POV-Ray 3.7 reference, "Transformations": a pattern moves with its
  // transform), and uv_mapping puts (u, v) at (x, y, 0), so the pigment takes
  // M^-1: x' = p x + q y + tx, y' = r x + s y + ty, written as POV-Ray's
  // row-vector matrix <p, r, 0, q, s, 0, 0, 0, 1, tx, ty, 0>, in double
  // precision. Empty for the identity.
  std::string uv_transform_sdl(const TextureRef& t) const {
    if (!t.has_uv_transform()) return "";
    const double a = t.uv_rows[0].x, b = t.uv_rows[0].y, c = t.uv_rows[0].z;
    const double d = t.uv_rows[1].x, e = t.uv_rows[1].y, f = t.uv_rows[1].z;
    const double det = a * e - b * d;  // not 0: scene validation
    const double p = e / det, q = -b / det, r = -d / det, s = a / det;
    const double tx = -(p * c + q * f), ty = -(r * c + s * f);
    return " matrix <" + number(p) + ", " + number(r) + ", 0, " + number(q) + ", " + number(s) + ", 0, 0, 0, 1, " +
           number(tx) + ", " + number(ty) + ", 0>";
  }

  void textures() {
    texture_names_.assign(scene_.materials.size(), std::string());
    shadow_names_.assign(scene_.materials.size(), std::string());
    textured_.assign(scene_.materials.size(), false);
    for (std::uint32_t k : used_materials_) {
      const Material& m = scene_.materials[k];
      Rgb pigment;
      float transmit;
      std::string image = texture_pigment(m, k);
      Material lit = m;
      if (!image.empty()) {
        // The finish's coefficients for a white pigment: the image is it.
        lit.ka = m.ambient_reflectivity();
        lit.kd = Rgb(1.0f);
        lit.transmit = 0.0f;
      }
      const std::string finish = material_finish(lit, k, pigment, transmit);
      const std::string name = identifier("T", m.name, k);
      texture_names_[k] = name;
      std::string pig = !image.empty() ? image
                        : transmit > 0.0f || filter_ > 0.0f
                            ? "rgbft <" + number(pigment.r) + ", " + number(pigment.g) + ", " + number(pigment.b) +
                                  ", " + number(filter_) + ", " + number(transmit) + ">"
                            : "rgb " + vec3(pigment);
      sdl_ += "#declare " + name + " = texture {  // material " + std::to_string(k) + " \"" +
              comment_text(m.name) + "\"\n  pigment { " + pig + " }\n  finish { " + finish + " }\n}\n";
      if (ks_filter_layer(lit))
        sdl_ += "  texture {  // ks's colour (ks_filter_layer)\n  pigment { rgbf <" + number(ks_filter_colour(lit).r) +
                ", " + number(ks_filter_colour(lit).g) + ", " + number(ks_filter_colour(lit).b) +
                ", 1> }\n  finish { ambient 0 diffuse 0 }\n}\n";
      if (raytrace_ && !lights_.empty() && m.fresnel && m.transmit > 0.0f && !options_.only) {
        shadow_names_[k] = identifier("S", m.name, k);
        sdl_ += "#declare " + shadow_names_[k] + " = " + shadow_caster_texture(m) + "\n";
      }
    }
    sdl_ += "\n";
  }

  // What our shadow feelers keep at each crossing of a Fresnel glass
  // (WhittedIntegrator::feeler_crossing: transmit tint (1 - F), F on the air
  // side at the feeler's angle, entering or leaving), as a POV-Ray texture
  // for a copy of the glass's mesh that only shadow rays see (meshes():
  // no_image and no_reflection hide it from every ray that starts at the
  // camera, refracted or reflected, POV-Ray 3.7 trace.h
  // NoSomethingFlagRayObjectCondition with Ray::IsImageRay; the glass
  // itself is no_shadow). POV-Ray's shadow rays ignore Fresnel: at each
  // surface they keep the pigment's filter x colour + transmit (trace.cpp
  // ComputeShadowTexture), with the pigment evaluated for the shadow ray
  // and a normal turned to face its origin (ComputeShadowColour). The aoi
  // pattern is the angle between that normal and the ray over pi, in
  // [1/2, 1] there, so a colour_map over it gives the crossing our weight:
  // 256 entries (POV-Ray's most, frame.h MAX_BLEND_MAP_ENTRIES) evenly in
  // angle, linearly interpolated, are within 0.05/255 of 1 - F for n = 1.45.
  std::string shadow_caster_texture(const Material& m) const {
    constexpr int kEntries = 256;
    std::string map;
    map.reserve(64 * kEntries);
    for (int i = 0; i < kEntries; ++i) {
      const double aoi = 0.5 + 0.5 * i / (kEntries - 1);
      const float cos_i = static_cast<float>(-std::cos(kPi * aoi));
      const Rgb pass = m.transmit * m.tint * (1.0f - fresnel_reflectance(cos_i, 1.0f, m.ior));
      map += "\n    [" + number(aoi) + " rgbf <" + number(pass.r) + ", " + number(pass.g) + ", " + number(pass.b) +
             ", 1>]";
    }
    return "texture {  // shadow feelers through material \"" + comment_text(m.name) +
           "\" (shadow_caster_texture)\n  pigment { aoi colour_map {" + map +
           "\n  } }\n  finish { ambient 0 diffuse 0 }\n}\n";
  }

  // The id pass's texture for material slot `slot` of object `object`.
  std::string id_texture(std::uint32_t material, std::size_t serial) const {
    const Material& m = scene_.materials[material];
    const Rgb c = id_colour(serial);
    const bool lit = !baked_ && !radiosity_ && !lights_.empty();
    std::string finish = lit ? "ambient 0 diffuse 0.5 brilliance 0 emission 0.5" : "ambient 0 diffuse 0 emission 1";
    std::string pig = "rgb " + vec3(c);
    if (raytrace_) {
      if (m.reflect != Rgb(0.0f)) finish += " reflection { rgb " + vec3(m.reflect) + " }";
      if (m.transmit > 0.0f)
        pig = "rgbt <" + number(c.r) + ", " + number(c.g) + ", " + number(c.b) + ", " + number(m.transmit) + ">";
    }
    return "texture { pigment { " + pig + " } finish { " + finish + " } }";
  }

  // A mesh as mesh2 writes it: vertices [first, end) of `positions` (and of
  // `normals`, shaded smooth), triangles indexing them from `first`, corner
  // uvs looked up by each triangle's index in `source` in the scene's mesh.
  struct MeshView {
    const std::vector<glm::vec3>& positions;
    const std::vector<glm::vec3>& normals;
    const std::vector<glm::uvec3>& triangles;
    const std::vector<std::uint32_t>& source;
    const std::vector<glm::vec2>& uvs;
    std::uint32_t first = 0, end = 0;
  };

  // Material slots of a run of triangles, in order of first use:
  // `keys[t]` of each triangle, and per triangle its slot's position.
  struct Slots {
    std::vector<std::uint32_t> keys;
    std::vector<std::uint32_t> slot_of;
  };
  static Slots slots_of(const std::vector<std::uint32_t>& tris, const std::vector<std::uint32_t>& key_of) {
    Slots s;
    s.slot_of.resize(tris.size());
    for (std::size_t i = 0; i < tris.size(); ++i) {
      const std::uint32_t k = key_of[tris[i]];
      auto it = std::find(s.keys.begin(), s.keys.end(), k);
      if (it == s.keys.end()) it = s.keys.insert(s.keys.end(), k);
      s.slot_of[i] = static_cast<std::uint32_t>(it - s.keys.begin());
    }
    return s;
  }

  // The textures of materials `materials` (one per slot): what the image
  // shows, and what the shadow feelers of a Fresnel glass see.
  struct SlotTextures {
    std::vector<std::string> list, shadows;
    bool fresnel = false;
  };
  SlotTextures slot_textures(const std::vector<std::uint32_t>& materials, std::size_t& id_serial) const {
    SlotTextures t;
    for (std::uint32_t m : materials) {
      if (id_pass_) {
        t.list.push_back(id_texture(m, id_serial++));
        continue;
      }
      t.list.push_back("texture { " + texture_names_[m] + " }");
      t.fresnel = t.fresnel || !shadow_names_[m].empty();
      t.shadows.push_back("texture { " + (shadow_names_[m].empty() ? texture_names_[m] : shadow_names_[m]) + " }");
    }
    return t;
  }

  // vertex_vectors, normal_vectors, uv_vectors and the textured faces of
  // `tris` (textures `list` by slot; none when empty: the object gives it).
  std::string mesh_body(const MeshView& view, const std::vector<std::uint32_t>& tris, const Slots& slots,
                        const std::vector<std::uint32_t>& materials, const std::vector<std::string>& list) const {
    std::string uv_indices;
    const std::string uvs = uv_vectors(view, tris, materials, uv_indices);
    return mesh_points(view) + uvs + textured_faces(view, tris, slots.slot_of, list, uv_indices);
  }

  void meshes() {
    // Triangles of each object, in geometry order (none for an instance
    // unless flattened).
    std::vector<std::vector<std::uint32_t>> by_object(scene_.objects.size());
    for (std::size_t t = 0; t < geometry_.triangles.size(); ++t)
      by_object[geometry_.triangle_object[t]].push_back(static_cast<std::uint32_t>(t));
    std::size_t id_serial = 0;
    std::unique_ptr<Illumination> illumination;
    std::unique_ptr<CameraModel> camera;
    if (baked_ && !id_pass_) {
      illumination = std::make_unique<Illumination>(scene_);
      camera = std::make_unique<CameraModel>(scene_.camera, scene_.camera.width, scene_.camera.height);
      sdl_ += scene_.render.shading == Shading::gouraud
                  ? "// Gouraud shading: the lit vertex colours, clamped as the fixed pipeline does, which POV-Ray\n"
                    "// interpolates across each triangle.\n"
                  : "// Flat shading: each triangle's colour, lit once at its centroid with its face normal.\n";
      sdl_ += "#declare F_baked = finish { ambient 0 diffuse 0 emission 1 }\n\n";
    }
    for (std::size_t o = 0; o < scene_.objects.size(); ++o) {
      if (by_object[o].empty()) continue;
      if (baked_ && !id_pass_) {
        baked_object(o, by_object[o], *illumination, *camera);
      } else {
        world_object(o, by_object[o], id_serial);
      }
    }
    instances(id_serial);
  }

  MeshView world_view(std::size_t o) const {
    return {geometry_.positions, geometry_.normals, geometry_.triangles, geometry_.triangle_source,
            object_mesh(scene_, scene_.objects[o]).uvs, geometry_.object_first_vertex[o],
            geometry_.object_first_vertex[o + 1]};
  }

  std::string object_comment(std::size_t o) const {
    return "object " + std::to_string(o) + " \"" + comment_text(scene_.objects[o].name) + "\"";
  }

  // Neither the rasterizer nor radiosity's final gather casts shadow
  // feelers from lights (issue 6: never `shadowless` lights); a Fresnel
  // glass casts its shadow through its caster copy.
  bool no_shadow(bool caster) const { return !raytrace_ || caster; }

  void baked_object(std::size_t o, const std::vector<std::uint32_t>& tris, const Illumination& illumination,
                    const CameraModel& camera) {
    const MeshView view = world_view(o);
    const Slots slots = slots_of(tris, geometry_.triangle_material);
    sdl_ += "mesh2 {  // " + object_comment(o) + "\n" + mesh_points(view) +
            baked_textures(tris, slots.slot_of, slots.keys, view.first, illumination, camera) + "  no_shadow\n}\n\n";
  }

  // An object in world space, its textures in the mesh.
  void world_object(std::size_t o, const std::vector<std::uint32_t>& tris, std::size_t& id_serial) {
    const Slots slots = slots_of(tris, geometry_.triangle_material);
    world_mesh(o, world_view(o), tris, slots, slots.keys, id_serial);
  }
  void world_mesh(std::size_t o, const MeshView& view, const std::vector<std::uint32_t>& tris, const Slots& slots,
                  const std::vector<std::uint32_t>& materials, std::size_t& id_serial) {
    const SlotTextures t = slot_textures(materials, id_serial);
    std::string s = "mesh2 {  // " + object_comment(o) + "\n" + mesh_body(view, tris, slots, materials, t.list);
    if (raytrace_) s += interior(o, materials);
    if (no_shadow(t.fresnel)) s += "  no_shadow\n";
    sdl_ += s + "}\n\n";
    if (t.fresnel)
      sdl_ += "mesh2 {  // object " + std::to_string(o) + "'s shadow feelers (shadow_caster_texture)\n" +
              mesh_body(view, tris, slots, materials, t.shadows) + "  no_image\n  no_reflection\n}\n\n";
  }

  // vertex_vectors, and normal_vectors where we shade with interpolated
  // normals, of the view's vertices.
  std::string mesh_points(const MeshView& view) const {
    std::string s;
    s.reserve(128 * (view.end - view.first));
    s += "  vertex_vectors {\n    " + std::to_string(view.end - view.first);
    for (std::uint32_t v = view.first; v < view.end; ++v) s += ",\n    " + vec3(view.positions[v]);
    s += "\n  }\n";
    if (!smooth()) return s;
    s += "  normal_vectors {\n    " + std::to_string(view.end - view.first);
    for (std::uint32_t v = view.first; v < view.end; ++v) s += ",\n    " + vec3(view.normals[v]);
    return s + "\n  }\n";
  }
  bool smooth() const {
    return !radiosity_ && !id_pass_ && (raytrace_ || (raster_ && scene_.render.shading == Shading::phong));
  }

  // face_indices of `tris` with their textures (a texture_list indexed per
  // face when there are several, else the one texture for the whole mesh,
  // which as a modifier follows the `uv_indices`).
  std::string textured_faces(const MeshView& view, const std::vector<std::uint32_t>& tris,
                             const std::vector<std::uint32_t>& slot_of, const std::vector<std::string>& list,
                             const std::string& uv_indices) const {
    std::string s;
    if (list.size() > 1) {
      s += "  texture_list {\n    " + std::to_string(list.size());
      for (const std::string& t : list) s += ",\n    " + t;
      s += "\n  }\n";
    }
    s += "  face_indices {\n    " + std::to_string(tris.size());
    for (std::size_t i = 0; i < tris.size(); ++i) {
      const glm::uvec3 t = view.triangles[tris[i]] - glm::uvec3(view.first);
      s += ",\n    <" + std::to_string(t.x) + ", " + std::to_string(t.y) + ", " + std::to_string(t.z) + ">";
      if (list.size() > 1) s += ", " + std::to_string(slot_of[i]);
    }
    s += "\n  }\n" + uv_indices;
    if (list.size() == 1) s += "  " + list[0] + "\n";
    return s;
  }

  // Per-corner uv_vectors and one uv_indices entry per face, when one of
  // `materials` is exported with an image_map.
  // (mesh2 wants uv_indices after face_indices: returned in `indices_out`.)
  std::string uv_vectors(const MeshView& view, const std::vector<std::uint32_t>& tris,
                         const std::vector<std::uint32_t>& materials, std::string& indices_out) const {
    bool any = false;
    for (std::uint32_t m : materials) any = any || (!id_pass_ && m < textured_.size() && textured_[m]);
    if (!any || view.uvs.empty()) return "";
    std::string s = "  uv_vectors {\n    " + std::to_string(3 * tris.size());
    std::string indices = "  uv_indices {\n    " + std::to_string(tris.size());
    for (std::size_t i = 0; i < tris.size(); ++i) {
      const std::size_t source = view.source[tris[i]];
      for (int k = 0; k < 3; ++k) {
        const glm::vec2& uv = view.uvs[3 * source + k];
        s += ",\n    <" + number(uv.x) + ", " + number(uv.y) + ">";
      }
      indices += ",\n    <" + std::to_string(3 * i) + ", " + std::to_string(3 * i + 1) + ", " +
                 std::to_string(3 * i + 2) + ">";
    }
    indices_out = indices + "\n  }\n";
    return s + "\n  }\n";
  }

  // Instances (issue 15): each shared mesh is declared once in its object
  // space (#declare M_... = mesh2) and every instance is an
  // `object { M_... matrix <world_from_object> }` with its own materials.
  // POV-Ray transforms rays into object space and normals by the inverse
  // transpose, as we do (ObjectPlacement). A mesh with one material slot
  // takes each instance's texture on the object; a mesh with several slots
  // holds its texture_list, so it is declared once per distinct set of
  // materials (once per object in the id pass, whose colours are per object).
  void instances(std::size_t& id_serial) {
    std::map<std::string, Declared> declared;
    for (std::size_t k = 0; k < geometry_.instances.size(); ++k) {
      const InstanceGeometry& i = geometry_.instances[k];
      const MeshGeometry& mesh = geometry_.meshes[i.mesh];
      const Slots slots = slots_of(all_triangles(mesh), mesh.triangle_slot);
      std::vector<std::uint32_t> materials;
      for (std::uint32_t slot : slots.keys) materials.push_back(i.materials[slot]);
      if (!shares_normals(i)) {
        world_instance(i, slots, materials, id_serial);
        continue;
      }
      const bool on_object = slots.keys.size() == 1;
      const std::string key = std::to_string(i.mesh) + " " +
                              (on_object ? std::string() : id_pass_ ? std::to_string(i.object) : join(materials));
      SlotTextures t = slot_textures(materials, id_serial);
      auto it = declared.find(key);
      if (it == declared.end()) it = declared.emplace(key, declare_mesh(k, slots, materials, on_object, t)).first;
      place_instance(i, it->second, on_object ? t : SlotTextures{{}, {}, t.fresnel}, materials);
    }
  }

  struct Declared {
    std::string name, caster;  // the caster's name when it has its own declaration
  };

  static std::vector<std::uint32_t> all_triangles(const MeshGeometry& mesh) {
    std::vector<std::uint32_t> tris(mesh.triangles.size());
    for (std::size_t t = 0; t < tris.size(); ++t) tris[t] = static_cast<std::uint32_t>(t);
    return tris;
  }
  static std::string join(const std::vector<std::uint32_t>& values) {
    std::string s;
    for (std::uint32_t v : values) s += std::to_string(v) + ",";
    return s;
  }

  // Whether the shared mesh's own normals give POV-Ray's smooth normal ours
  // under instance i's transform A. We transform each vertex normal and
  // renormalize it (ObjectPlacement::normal), then interpolate; POV-Ray
  // normalizes the mesh2's normal_vectors as it parses them (parse.cpp,
  // Parse_Mesh2), interpolates them, then transforms by A^-T and
  // normalizes. The two agree when |A^-T n| is the same at every vertex:
  // for a rotation with uniform scale (and mirror), and for rescaled
  // normals (GL_RESCALE_NORMAL, not renormalized) of unit length. Under a
  // non-uniform scale no object-space normals POV-Ray accepts would do: such
  // an instance is written as its own copy in world space.
  bool shares_normals(const InstanceGeometry& i) const {
    if (!smooth()) return true;
    const MeshGeometry& mesh = geometry_.meshes[i.mesh];
    if (i.placement.rescaled)
      return std::all_of(mesh.normals.begin(), mesh.normals.end(),
                         [](const glm::vec3& n) { return std::abs(glm::length(n) - 1.0f) <= 1e-6f; });
    const glm::dmat3 a(glm::mat3(i.placement.world_from_object));
    const glm::dmat3 g = glm::transpose(a) * a;
    const double scale = (g[0][0] + g[1][1] + g[2][2]) / 3.0;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r)
        if (std::abs(g[c][r] / scale - (r == c ? 1.0 : 0.0)) > 1e-6) return false;
    return true;
  }

  // An instance POV-Ray cannot place exactly (shares_normals), as the
  // flattened geometry holds it: world positions and normals, bit for bit.
  void world_instance(const InstanceGeometry& i, const Slots& slots, const std::vector<std::uint32_t>& materials,
                      std::size_t& id_serial) {
    const MeshGeometry& mesh = geometry_.meshes[i.mesh];
    std::vector<glm::vec3> positions(mesh.positions.size()), normals(mesh.normals.size());
    for (std::size_t v = 0; v < positions.size(); ++v) positions[v] = i.placement.position(mesh.positions[v]);
    for (std::size_t v = 0; v < normals.size(); ++v) normals[v] = i.placement.normal(mesh.normals[v]);
    const MeshView view{positions, normals, mesh.triangles, mesh.triangle_source, scene_.meshes[i.mesh].mesh.uvs, 0,
                        static_cast<std::uint32_t>(positions.size())};
    out_.notes.push_back(object_comment(i.object) + " is scaled non-uniformly: written as its own mesh in world "
                         "space (POV-Ray normalizes a mesh2's normals before its transform, we after)");
    world_mesh(i.object, view, all_triangles(mesh), slots, materials, id_serial);
  }

  Declared declare_mesh(std::size_t instance, const Slots& slots, const std::vector<std::uint32_t>& materials,
                        bool on_object, const SlotTextures& t) {
    const InstanceGeometry& i = geometry_.instances[instance];
    const MeshGeometry& mesh = geometry_.meshes[i.mesh];
    const MeshView view{mesh.positions, mesh.normals, mesh.triangles, mesh.triangle_source,
                        scene_.meshes[i.mesh].mesh.uvs, 0, static_cast<std::uint32_t>(mesh.positions.size())};
    const std::vector<std::uint32_t> tris = all_triangles(mesh);
    Declared d;
    d.name = identifier("M", scene_.meshes[i.mesh].name, declared_++);
    sdl_ += "#declare " + d.name + " = mesh2 {  // shared mesh " + std::to_string(i.mesh) + " \"" +
            comment_text(scene_.meshes[i.mesh].name) + "\", object space\n" +
            mesh_body(view, tris, slots, materials, on_object ? std::vector<std::string>() : t.list) + "}\n";
    if (t.fresnel && !on_object) {
      d.caster = d.name + "_shadow";
      sdl_ += "#declare " + d.caster + " = mesh2 {  // its shadow feelers (shadow_caster_texture)\n" +
              mesh_body(view, tris, slots, materials, t.shadows) + "}\n";
    }
    sdl_ += "\n";
    return d;
  }

  // POV-Ray's matrix maps a row vector: p' = p M, rows the images of x, y,
  // z and the translation, i.e. glm's columns.
  static std::string pov_matrix(const glm::mat4& m) {
    std::string s = "  matrix <";
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 3; ++r) s += number(m[c][r]) + (c == 3 && r == 2 ? ">\n" : ", ");
    return s;
  }

  // `t` holds the object's texture (one slot), or none (the mesh's own).
  void place_instance(const InstanceGeometry& i, const Declared& d, const SlotTextures& t,
                      const std::vector<std::uint32_t>& materials) {
    const std::string matrix = pov_matrix(i.placement.world_from_object);
    std::string s = "object {  // " + object_comment(i.object) + ", an instance of shared mesh " +
                    std::to_string(i.mesh) + "\n  " + d.name + "\n";
    if (!t.list.empty()) s += "  " + t.list[0] + "\n";
    if (raytrace_) s += interior(i.object, materials);
    s += matrix;
    if (no_shadow(t.fresnel)) s += "  no_shadow\n";
    sdl_ += s + "}\n";
    if (!t.fresnel) return;
    sdl_ += "object {  // object " + std::to_string(i.object) + "'s shadow feelers (shadow_caster_texture)\n  " +
            (d.caster.empty() ? d.name + "\n  " + t.shadows[0] : d.caster) + "\n" + matrix +
            "  no_image\n  no_reflection\n}\n";
  }

  std::string interior(std::size_t object, const std::vector<std::uint32_t>& slots) {
    float ior = 0.0f;
    for (std::uint32_t m : slots) {
      const Material& mat = scene_.materials[m];
      // The ior matters for refraction and Fresnel, both only where light is transmitted.
      if (mat.transmit <= 0.0f) continue;
      if (ior == 0.0f) {
        ior = mat.ior;
      } else if (mat.ior != ior) {
        approximate(index_path("objects", object) + ".materials",
                    "POV-Ray has one interior per object: every material of it refracts with ior " + number(ior));
      }
    }
    if (ior == 0.0f) return "";
    return "  interior { ior " + number(ior) + " }\n";
  }

  // Raster shading that needs no light in POV-Ray (issue 6): the colours
  // our rasterizer computes, as textures with emission only. Gouraud: one
  // texture per (vertex, material slot, side) that some triangle uses, lit
  // with Illumination as the rasterizer lights a vertex, interpolated by
  // POV-Ray. Flat: one per triangle, lit at its centroid with the face
  // normal (raster_renderer.h). A back-facing triangle takes the reversed
  // normal when the model lights back faces so.
  std::string baked_textures(const std::vector<std::uint32_t>& tris, const std::vector<std::uint32_t>& slot_of,
                             const std::vector<std::uint32_t>& slots, std::uint32_t first,
                             const Illumination& illumination, const CameraModel& camera) {
    const bool flat = scene_.render.shading == Shading::flat;
    for (std::uint32_t m : slots)
      if (scene_.materials[m].textured())
        approximate(index_path("materials", m) + ".kd_texture",
                    "baked flat and Gouraud colours cannot be multiplied by an image in POV-Ray: the texture is left "
                    "out (ray trace, or raster with Phong shading, to compare it)");
    std::unordered_map<std::uint64_t, std::uint32_t> texture_of;
    std::string list;
    std::uint32_t count = 0;
    auto texture = [&](const Rgb& colour) {
      list += ",\n    texture { pigment { rgb " + vec3(glm::clamp(colour, Rgb(0.0f), Rgb(1.0f))) +
              " } finish { F_baked } }";
      return count++;
    };
    std::string faces = "  face_indices {\n    " + std::to_string(tris.size());
    for (std::size_t i = 0; i < tris.size(); ++i) {
      const glm::uvec3 tri = geometry_.triangles[tris[i]];
      const glm::vec3& fn = geometry_.face_normals[tris[i]];
      const bool back = glm::dot(fn, camera.to_eye(geometry_.positions[tri.x])) < 0.0f;
      const bool flip = back && illumination.reverses_back_faces();
      const Material& m = scene_.materials[slots[slot_of[i]]];
      const glm::uvec3 t = tri - glm::uvec3(first);
      faces += ",\n    <" + std::to_string(t.x) + ", " + std::to_string(t.y) + ", " + std::to_string(t.z) + ">, ";
      if (flat) {
        const glm::vec3 centroid =
            (geometry_.positions[tri.x] + geometry_.positions[tri.y] + geometry_.positions[tri.z]) * (1.0f / 3.0f);
        faces += std::to_string(
            texture(illumination.shade({centroid, flip ? -fn : fn, camera.to_eye(centroid)}, m)));
        continue;
      }
      std::uint32_t tex[3];
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t v = tri[c];
        const std::uint64_t key = (static_cast<std::uint64_t>(v) << 32) | (slot_of[i] << 1) | (flip ? 1u : 0u);
        auto it = texture_of.find(key);
        if (it == texture_of.end()) {
          const glm::vec3 p = geometry_.positions[v];
          const glm::vec3 n = flip ? -geometry_.normals[v] : geometry_.normals[v];
          it = texture_of.emplace(key, texture(illumination.shade({p, n, camera.to_eye(p)}, m))).first;
        }
        tex[c] = it->second;
      }
      faces += std::to_string(tex[0]) + ", " + std::to_string(tex[1]) + ", " + std::to_string(tex[2]);
    }
    faces += "\n  }\n";
    return "  texture_list {\n    " + std::to_string(count) + list + "\n  }\n" + faces;
  }

  void notes() {
    if (id_pass_) return;
    if (radiosity_)
      out_.notes.push_back(
          "POV-Ray computes radiosity by Ward-style irradiance caching (count 1000, error_bound 0.5, 3 bounces), "
          "not by solving B = E + MB over patches: expect agreement at the percent level, not exactness");
    if (opengl_ && !scene_.render.two_sided && !baked_)
      out_.notes.push_back(
          "POV-Ray lights both sides of every surface: a back face the camera sees is lit with its normal "
          "reversed, where one-sided OpenGL lighting uses the front normal");
  }

  const Scene& scene_;
  const SceneGeometry& geometry_;
  const ExportOptions& options_;
  SdlExport& out_;
  std::vector<PreparedLight> lights_;
  bool id_pass_, raster_, raytrace_, radiosity_, baked_, opengl_;
  glm::dvec3 centre_{0.0};
  double radius_ = 1.0;
  std::vector<std::uint32_t> used_materials_;
  std::vector<std::string> texture_names_;
  std::vector<std::string> shadow_names_;  // per material: its shadow_caster_texture, if it has one
  std::vector<bool> textured_;  // per material: exported with an image_map
  std::size_t declared_ = 0;    // shared-mesh declarations written
  float filter_ = 0.0f;  // the filter channel of the last material_finish's pigment

 public:
  std::string sdl_;
};

}  // namespace

std::string make_ini(const ExportOptions& options, int width, int height) {
  check_file_name(options.sdl_file, "sdl file name");
  check_file_name(options.image_file, "image file name");
  // Every setting the system povray.ini might change is set here (it turns
  // Display on and writes 8-bit PNG). Version=3.7 here rather than a
  // Declare= on the command line, which would warn.
  std::string ini =
      "; Written by illum (povray_compare). Render with: povray <this file>\n"
      "Version=3.7\n"
      "Input_File_Name=\"" + options.sdl_file + "\"\n"
      "Output_File_Name=\"" + options.image_file + "\"\n"
      "Output_to_File=on\nOutput_File_Type=N\nBits_Per_Color=16\nOutput_Alpha=off\nFile_Gamma=1.0\n"
      "Display=off\nPause_When_Done=off\nVerbose=off\n"
      "Width=" + std::to_string(width) + "\nHeight=" + std::to_string(height) + "\n"
      "; One ray through each pixel centre.\nAntialias=off\nJitter=off\nDither=off\n"
      "High_Reproducibility=on\n"
      "Warning_Level=5\n";
  if (options.threads > 0) ini += "Work_Threads=" + std::to_string(options.threads) + "\n";
  return ini;
}

void check_isolable(const Scene& scene, illum::Pass pass) {
  const auto refuse = [&](const std::string& why) {
    throw Error(Status::unsupported, "pass",
                std::string("POV-Ray cannot draw the ") + pass_name(pass) + " pass alone: " + why);
  };
  switch (pass) {
    case illum::Pass::emission: case illum::Pass::ambient: case illum::Pass::diffuse:
    case illum::Pass::specular: case illum::Pass::background:
      break;
    case illum::Pass::reflection: case illum::Pass::transmission:
      refuse("a POV-Ray finish holds for every ray that meets a surface, so what a mirror or glass shows cannot keep "
             "its whole colour while the mirror or glass drops its own (POV-Ray can hold emission, ambient, diffuse, "
             "specular and background alone)");
    case illum::Pass::direct: case illum::Pass::indirect:
      refuse("it is radiosity's, and POV-Ray's radiosity (irradiance caching) has no such split");
    default:
      refuse("POV-Ray renders colours only, a utility pass (depth, normal, object or material index) has no "
             "counterpart there");
  }
  const RenderSettings& r = scene.render;
  if (r.method == Method::radiosity)
    refuse("POV-Ray's radiosity (irradiance caching) cannot be split into our terms; compare the whole image");
  if (r.method == Method::raster && r.shading != Shading::phong)
    refuse("flat and Gouraud colours are exported baked, whole; compare with --shading phong");
  if (!method_passes(r.method).contains(pass))
    refuse(std::string("the ") + method_name(r.method) + " method makes no such pass");
  if (r.method != Method::raytrace || scene.lights.empty() ||
      (pass != illum::Pass::diffuse && pass != illum::Pass::specular))
    return;
  for (const Object& o : scene.objects)
    for (std::uint32_t m : o.materials)
      if (scene.materials[m].transmit > 0.0f)
        refuse(index_path("materials", m) + " (\"" + comment_text(scene.materials[m].name) +
               "\") transmits light: POV-Ray cannot make a surface opaque to the camera and keep the shadow it casts "
               "transmitting, as our shadow feelers do");
}

SdlExport export_scene(const Scene& scene, const SceneGeometry& geometry, const ExportOptions& options) {
  SdlExport out;
  const SampleGrid grid(options.pass == Pass::id ? 1 : scene.render.samples);
  out.samples_x = grid.nx;
  out.samples_y = grid.ny;
  out.width = scene.camera.width * grid.nx;
  out.height = scene.camera.height * grid.ny;
  out.ini = make_ini(options, out.width, out.height);
  SdlBuilder builder(scene, geometry, options, out);
  builder.build();
  out.sdl = std::move(builder.sdl_);
  return out;
}

}  // namespace illum::pov
