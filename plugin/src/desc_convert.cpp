#include "desc_convert.h"

#include <cmath>
#include <string>

#include "abi_support.h"
#include "texture_desc.h"
#include "core/scene/scene_io.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"

namespace illum::abi {
namespace {

std::string element(const char* array, std::size_t index) {
  return std::string(array) + "[" + std::to_string(index) + "]";
}

void require_finite(float v, const char* array, std::size_t index) {
  if (!std::isfinite(v))
    throw Error(Status::invalid_argument, element(array, index), std::isnan(v) ? "is NaN" : "is infinite");
}

std::optional<Rgb> optional_rgb(int32_t has, const float* rgb, const char* flag) {
  if (has != 0 && has != 1)
    throw Error(Status::invalid_argument, flag, "must be 0 or 1, got " + std::to_string(has));
  if (!has) return std::nullopt;
  return vec3_from(rgb);
}

bool flag_from(int32_t value, const char* argument) {
  if (value != 0 && value != 1)
    throw Error(Status::invalid_argument, argument, "must be 0 or 1, got " + std::to_string(value));
  return value == 1;
}

// A direction: finite and non-zero, normalized here since the C caller may
// pass any length (the scene's lights hold unit vectors).
glm::vec3 direction_from(const float* v, const char* argument) {
  for (int i = 0; i < 3; ++i) require_finite(v[i], argument, static_cast<std::size_t>(i));
  const glm::vec3 d = vec3_from(v);
  const float length = glm::length(d);
  if (!(length > 0.0f) || !std::isfinite(length))
    throw Error(Status::invalid_argument, argument, "must be a non-zero vector");
  return d / length;
}

template <class E>
std::optional<E> enum_from(int value, const char* argument, bool allow_default, int count, const char* names) {
  if (allow_default && value == -1) return std::nullopt;
  if (value < 0 || value >= count)
    throw Error(Status::invalid_argument, argument,
                std::to_string(value) + " is not one of " + names + (allow_default ? ", -1 (the scene's)" : ""));
  return static_cast<E>(value);
}

// The light's surface (validated with the scene: a directional or
// eye-space light with one, or u and v that span nothing, are refused there).
std::optional<LightArea> area_from(const IllumLightDesc& d) {
  switch (d.area_shape) {
    case ILLUM_AREA_NONE: return std::nullopt;
    case ILLUM_AREA_RECTANGLE: return LightArea{LightArea::Shape::rectangle, vec3_from(d.area_u), vec3_from(d.area_v)};
    case ILLUM_AREA_DISK: return LightArea{LightArea::Shape::disk, vec3_from(d.area_u), vec3_from(d.area_v)};
    default:
      throw Error(Status::invalid_argument, "desc.area_shape",
                  std::to_string(d.area_shape) + " is not one of 0 (none), 1 (rectangle), 2 (disk)");
  }
}

}  // namespace

std::optional<Method> method_from(int value, const char* argument, bool allow_default) {
  return enum_from<Method>(value, argument, allow_default, 3, "0 (raster), 1 (raytrace), 2 (radiosity)");
}
std::optional<Model> model_from(int value, const char* argument, bool allow_default) {
  return enum_from<Model>(value, argument, allow_default, 2, "0 (phong), 1 (opengl)");
}
std::optional<Shading> shading_from(int value, const char* argument, bool allow_default) {
  return enum_from<Shading>(value, argument, allow_default, 3, "0 (flat), 1 (gouraud), 2 (phong)");
}

Camera camera_from_desc(const IllumCameraDesc& d) {
  Camera c;
  c.projection = flag_from(d.orthographic, "desc.orthographic") ? Camera::Projection::orthographic
                                                                 : Camera::Projection::perspective;
  c.world_from_camera = matrix_from_rows(d.world_from_camera, "desc.world_from_camera");
  c.fov_y = d.fov_y;
  c.ortho_height = d.ortho_height;
  c.width = checked_int(d.width, "desc.width");
  c.height = checked_int(d.height, "desc.height");
  c.near = d.near_clip;
  c.far = d.far_clip;
  return c;
}

void desc_from_camera(const Camera& c, IllumCameraDesc& d) {
  d.orthographic = c.projection == Camera::Projection::orthographic ? 1 : 0;
  rows_from_matrix(c.world_from_camera, d.world_from_camera);
  d.fov_y = c.fov_y;
  d.ortho_height = c.ortho_height;
  d.width = static_cast<uint32_t>(c.width);
  d.height = static_cast<uint32_t>(c.height);
  d.near_clip = c.near;
  d.far_clip = c.far;
}

Material material_from_desc(const IllumMaterialDesc& d) {
  require_pointer(d.name, "desc.name");
  Material m;
  m.name = d.name;
  m.kd = vec3_from(d.kd);
  m.ks = vec3_from(d.ks);
  m.n = d.n;
  m.ka = optional_rgb(d.has_ka, d.ka, "desc.has_ka");
  m.emission = vec3_from(d.emission);
  m.reflect = flag_from(d.has_reflect_color, "desc.has_reflect_color") ? vec3_from(d.reflect_color) : Rgb(d.reflect);
  m.transmit = d.transmit;
  m.ior = d.ior;
  m.tint = vec3_from(d.tint);
  m.fresnel = flag_from(d.fresnel, "desc.fresnel");
  textures_from_desc(d, m);
  return m;
}

void desc_from_material(const Material& m, IllumMaterialDesc& d) {
  d.name = nullptr;
  store_vec3(m.kd, d.kd);
  store_vec3(m.ks, d.ks);
  d.n = m.n;
  d.has_ka = m.ka ? 1 : 0;
  store_vec3(m.ambient_reflectivity(), d.ka);
  store_vec3(m.emission, d.emission);
  const bool grey = m.reflect.r == m.reflect.g && m.reflect.g == m.reflect.b;
  d.reflect = grey ? m.reflect.r : (m.reflect.r + m.reflect.g + m.reflect.b) / 3.0f;
  d.has_reflect_color = grey ? 0 : 1;
  store_vec3(m.reflect, d.reflect_color);
  d.transmit = m.transmit;
  d.ior = m.ior;
  store_vec3(m.tint, d.tint);
  d.fresnel = m.fresnel ? 1 : 0;
  desc_from_textures(m, d);
}

Light light_from_desc(const IllumLightDesc& d) {
  Light l;
  switch (d.type) {
    case ILLUM_LIGHT_POINT: l.kind = PointLight{vec3_from(d.position)}; break;
    case ILLUM_LIGHT_DIRECTIONAL: l.kind = DirectionalLight{direction_from(d.direction, "desc.direction")}; break;
    case ILLUM_LIGHT_SPOT:
      l.kind = SpotLight{vec3_from(d.position), direction_from(d.direction, "desc.direction"), d.cutoff, d.exponent};
      break;
    default:
      throw Error(Status::invalid_argument, "desc.type",
                  std::to_string(d.type) + " is not one of 0 (point), 1 (directional), 2 (spot)");
  }
  l.color = vec3_from(d.color);
  l.ambient = vec3_from(d.ambient);
  l.diffuse = optional_rgb(d.has_diffuse, d.diffuse, "desc.has_diffuse");
  l.specular = optional_rgb(d.has_specular, d.specular, "desc.has_specular");
  l.attenuation = vec3_from(d.attenuation);
  if (d.falloff != ILLUM_FALLOFF_NONE && d.falloff != ILLUM_FALLOFF_LINEAR)
    throw Error(Status::invalid_argument, "desc.falloff",
                std::to_string(d.falloff) + " is not one of 0 (none), 1 (linear)");
  l.falloff = d.falloff == ILLUM_FALLOFF_LINEAR ? Falloff::linear : Falloff::none;
  l.eye_space = flag_from(d.eye_space, "desc.eye_space");
  l.area = area_from(d);
  return l;
}

void desc_from_light(const Light& l, IllumLightDesc& d) {
  const SpotLight default_spot;
  d.type = ILLUM_LIGHT_POINT;
  store_vec3(glm::vec3(0.0f), d.position);
  store_vec3(default_spot.direction, d.direction);
  d.cutoff = default_spot.cutoff;
  d.exponent = default_spot.exponent;
  if (const auto* p = std::get_if<PointLight>(&l.kind)) {
    store_vec3(p->position, d.position);
  } else if (const auto* dl = std::get_if<DirectionalLight>(&l.kind)) {
    d.type = ILLUM_LIGHT_DIRECTIONAL;
    store_vec3(dl->direction, d.direction);
  } else if (const auto* s = std::get_if<SpotLight>(&l.kind)) {
    d.type = ILLUM_LIGHT_SPOT;
    store_vec3(s->position, d.position);
    store_vec3(s->direction, d.direction);
    d.cutoff = s->cutoff;
    d.exponent = s->exponent;
  }
  store_vec3(l.color, d.color);
  store_vec3(l.ambient, d.ambient);
  d.has_diffuse = l.diffuse ? 1 : 0;
  store_vec3(l.diffuse_color(), d.diffuse);
  d.has_specular = l.specular ? 1 : 0;
  store_vec3(l.specular_color(), d.specular);
  store_vec3(l.attenuation, d.attenuation);
  d.falloff = l.falloff == Falloff::linear ? ILLUM_FALLOFF_LINEAR : ILLUM_FALLOFF_NONE;
  d.eye_space = l.eye_space ? 1 : 0;
  d.area_shape = !l.area ? ILLUM_AREA_NONE
                 : l.area->shape == LightArea::Shape::rectangle ? ILLUM_AREA_RECTANGLE
                                                                : ILLUM_AREA_DISK;
  store_vec3(l.area ? l.area->u : glm::vec3(0.0f), d.area_u);
  store_vec3(l.area ? l.area->v : glm::vec3(0.0f), d.area_v);
}

namespace {

// The arrays of a mesh desc, copied (the Session checks their values).
Mesh mesh_from_desc(const IllumMeshDesc& d) {
  const std::size_t nv = d.vertex_count, nt = d.triangle_count;
  if (nv > 0 && d.positions == nullptr)
    throw Error(Status::invalid_argument, "desc.positions", "is NULL but desc.vertex_count is " + std::to_string(nv));
  if (nt > 0 && d.triangles == nullptr)
    throw Error(Status::invalid_argument, "desc.triangles",
                "is NULL but desc.triangle_count is " + std::to_string(nt));
  check_memory(nv, sizeof(glm::vec3) * (d.normals ? 2 : 1), "desc.positions", "copying the mesh's vertices");
  check_memory(nt, sizeof(glm::uvec3) + (d.material_indices ? sizeof(std::uint32_t) : 0), "desc.triangles",
               "copying the mesh's triangles");
  Mesh mesh;
  mesh.positions.resize(nv);
  for (std::size_t v = 0; v < nv; ++v) mesh.positions[v] = vec3_from(d.positions + 3 * v);
  if (d.normals) {
    mesh.normals.resize(nv);
    for (std::size_t v = 0; v < nv; ++v) mesh.normals[v] = vec3_from(d.normals + 3 * v);
  }
  mesh.triangles.resize(nt);
  for (std::size_t t = 0; t < nt; ++t)
    mesh.triangles[t] = glm::uvec3(d.triangles[3 * t], d.triangles[3 * t + 1], d.triangles[3 * t + 2]);
  if (d.material_indices) mesh.material_indices.assign(d.material_indices, d.material_indices + nt);
  uvs_from_desc(d, mesh);
  return mesh;
}

// An object's name, transform and materials (`prefix` names the desc).
void place_object(Object& o, const char* name, const float* world_from_object, const std::uint32_t* materials,
                  std::uint32_t material_count, const std::string& prefix) {
  require_pointer(name, (prefix + ".name").c_str());
  if (material_count == 0)
    throw Error(Status::invalid_argument, prefix + ".material_count", "must be at least 1");
  require_pointer(materials, (prefix + ".materials").c_str());
  o.name = name;
  o.world_from_object = matrix_from_rows(world_from_object, prefix + ".world_from_object");
  o.materials.assign(materials, materials + material_count);
}

}  // namespace

Object object_from_desc(const IllumMeshDesc& d) {
  Object o;
  place_object(o, d.name, d.world_from_object, d.materials, d.material_count, "desc");
  o.mesh = mesh_from_desc(d);
  return o;
}

SharedMesh shared_mesh_from_desc(const IllumMeshDesc& d) {
  require_pointer(d.name, "desc.name");
  return {d.name, mesh_from_desc(d)};
}

Object instance_from_desc(const IllumInstanceDesc& d, const std::string& path) {
  Object o;
  place_object(o, d.name, d.world_from_object, d.materials, d.material_count, path);
  o.instance_of = d.shared_mesh;
  return o;
}

RenderSettings settings_from_desc(const IllumRenderSettings& d, const RenderSettings& current) {
  RenderSettings s = current;
  s.method = *method_from(d.method, "settings.method", false);
  s.model = *model_from(d.model, "settings.model", false);
  s.shading = *shading_from(d.shading, "settings.shading", false);
  s.local_viewer = flag_from(d.local_viewer, "settings.local_viewer");
  s.two_sided = flag_from(d.two_sided, "settings.two_sided");
  s.samples = checked_int(d.samples, "settings.samples");
  s.max_depth = checked_int(d.max_depth, "settings.max_depth");
  s.threads = checked_int(d.threads, "settings.threads");
  s.radiosity.max_patch_size = d.radiosity_max_patch_size;
  s.radiosity.tolerance = d.radiosity_tolerance;
  s.area_samples = checked_int(d.area_samples, "settings.area_samples");
  if (d.radiosity_display != 0 && d.radiosity_display != 1)
    throw Error(Status::invalid_argument, "settings.radiosity_display",
                std::to_string(d.radiosity_display) + " is not one of 0 (two-pass), 1 (Gouraud)");
  s.radiosity.display = d.radiosity_display == 1 ? RadiosityDisplay::gouraud : RadiosityDisplay::two_pass;
  s.radiosity.max_iterations = checked_int(d.radiosity_max_iterations, "settings.radiosity_max_iterations");
  s.radiosity.link_error = d.radiosity_link_error;
  s.radiosity.max_levels = checked_int(d.radiosity_max_levels, "settings.radiosity_max_levels");
  s.radiosity.cluster_distance = d.radiosity_cluster_distance;
  s.radiosity.visibility_rays = checked_int(d.radiosity_visibility_rays, "settings.radiosity_visibility_rays");
  return s;
}

void desc_from_settings(const RenderSettings& s, IllumRenderSettings& d) {
  d.method = static_cast<int32_t>(s.method);
  d.model = static_cast<int32_t>(s.model);
  d.shading = static_cast<int32_t>(s.shading);
  d.local_viewer = s.local_viewer ? 1 : 0;
  d.two_sided = s.two_sided ? 1 : 0;
  d.samples = static_cast<uint32_t>(s.samples);
  d.max_depth = static_cast<uint32_t>(s.max_depth);
  d.threads = static_cast<uint32_t>(s.threads);
  d.radiosity_max_patch_size = s.radiosity.max_patch_size;
  d.radiosity_tolerance = s.radiosity.tolerance;
  d.area_samples = static_cast<uint32_t>(s.area_samples);
  d.radiosity_display = s.radiosity.display == RadiosityDisplay::gouraud ? 1 : 0;
  d.radiosity_max_iterations = static_cast<uint32_t>(s.radiosity.max_iterations);
  d.radiosity_link_error = s.radiosity.link_error;
  d.radiosity_max_levels = static_cast<uint32_t>(s.radiosity.max_levels);
  d.radiosity_cluster_distance = s.radiosity.cluster_distance;
  d.radiosity_visibility_rays = static_cast<uint32_t>(s.radiosity.visibility_rays);
}

}  // namespace illum::abi
