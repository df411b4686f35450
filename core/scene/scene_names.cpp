// The names of the scene's enumerations, exactly as the scene file spells
// them (tests/scenes/README.md), in both directions.
#include <array>
#include <optional>
#include <string_view>
#include <utility>

#include "core/scene/scene.h"
#include "core/scene/scene_detail.h"
#include "core/scene/scene_io.h"

namespace illum {
namespace {

template <class E, std::size_t N>
std::optional<E> lookup(const std::array<E, N>& values, const char* (*name)(E), std::string_view text) {
  for (E v : values)
    if (text == name(v)) return v;
  return std::nullopt;
}

constexpr std::array<Method, 3> all_methods{Method::raster, Method::raytrace, Method::radiosity};
constexpr std::array<Model, 2> all_models{Model::phong, Model::opengl};
constexpr std::array<Shading, 3> all_shadings{Shading::flat, Shading::gouraud, Shading::phong};
constexpr std::array<NormalWeighting, 3> all_weightings{NormalWeighting::equal, NormalWeighting::area,
                                                        NormalWeighting::angle};

}  // namespace

const char* method_name(Method m) {
  switch (m) {
    case Method::raster: return "raster";
    case Method::raytrace: return "raytrace";
    case Method::radiosity: return "radiosity";
  }
  return "unknown";
}

const char* color_space_name(TextureRef::ColorSpace c) {
  switch (c) {
    case TextureRef::ColorSpace::srgb: return "srgb";
    case TextureRef::ColorSpace::raw: return "raw";
  }
  return "unknown";
}

const char* wrap_name(TextureRef::Wrap w) {
  switch (w) {
    case TextureRef::Wrap::repeat: return "repeat";
    case TextureRef::Wrap::clamp: return "clamp";
    case TextureRef::Wrap::mirror: return "mirror";
  }
  return "unknown";
}

const char* model_name(Model m) {
  switch (m) {
    case Model::phong: return "phong";
    case Model::opengl: return "opengl";
  }
  return "unknown";
}

const char* shading_name(Shading s) {
  switch (s) {
    case Shading::flat: return "flat";
    case Shading::gouraud: return "gouraud";
    case Shading::phong: return "phong";
  }
  return "unknown";
}

const char* normal_weighting_name(NormalWeighting w) {
  switch (w) {
    case NormalWeighting::equal: return "equal";
    case NormalWeighting::area: return "area";
    case NormalWeighting::angle: return "angle";
  }
  return "unknown";
}

std::optional<Method> method_from_name(std::string_view name) { return lookup(all_methods, method_name, name); }
std::optional<Model> model_from_name(std::string_view name) { return lookup(all_models, model_name, name); }
std::optional<Shading> shading_from_name(std::string_view name) {
  return lookup(all_shadings, shading_name, name);
}
std::optional<NormalWeighting> normal_weighting_from_name(std::string_view name) {
  return lookup(all_weightings, normal_weighting_name, name);
}

namespace scene_detail {

const char* projection_name(Camera::Projection p) {
  return p == Camera::Projection::orthographic ? "orthographic" : "perspective";
}

const char* falloff_name(Falloff f) { return f == Falloff::linear ? "linear" : "none"; }

const char* light_type_name(const LightKind& kind) {
  switch (kind.index()) {
    case 0: return "point";
    case 1: return "directional";
    default: return "spot";
  }
}

}  // namespace scene_detail
}  // namespace illum
