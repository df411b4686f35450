// validate_scene: every rule of the scene format (tests/scenes/README.md)
// that a Scene value can break, checked with the JSON path the value would
// have in a file. The reader calls it too, so a rule lives only here.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>

#include "core/scene/scene_detail.h"
#include "core/scene/scene_io.h"
#include "core/util/memory_limit.h"

namespace illum {
namespace scene_detail {
namespace {

constexpr float inf = std::numeric_limits<float>::infinity();

}  // namespace

void check_version(int version, Status status) {
  if (version > 1)
    throw Error(Status::unsupported, "illum",
                "format version " + std::to_string(version) + " is newer than this build supports (1)");
  if (version < 1)
    throw Error(status, "illum", std::to_string(version) + " is not a format version (this build reads version 1)");
}

namespace {

void check_camera(const Camera& camera, Status status) {
  check_affine(camera.world_from_camera, "camera.matrix", status);
  const glm::mat3 r(camera.world_from_camera);
  // Rigid to float precision: the reader's rigid_camera_matrix output, or a
  // look-at frame, is orthonormal within a few ulps; 1e-4 leaves room for
  // matrices made in other programs without letting scale or shear through.
  const float tol = 1e-4f;
  bool rigid = glm::determinant(r) > 0.0f;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      rigid = rigid && std::fabs(glm::dot(r[i], r[j]) - (i == j ? 1.0f : 0.0f)) <= tol;
  if (!rigid)
    throw Error(status, "camera.matrix",
                "is not a rigid transform (it has scale, shear or a mirror; rigid_camera_matrix() makes it one)");
  if (camera.projection != Camera::Projection::perspective && camera.projection != Camera::Projection::orthographic)
    throw Error(status, "camera.type", "is not \"perspective\" or \"orthographic\"");
  check_open(camera.fov_y, 0.0f, 180.0f, "camera.fov_y", status);
  check_open(camera.ortho_height, 0.0f, inf, "camera.ortho_height", status);
  check_int_at_least(camera.width, 1, "camera.resolution[0]", status);
  check_int_at_least(camera.height, 1, "camera.resolution[1]", status);
  check_open(camera.near, 0.0f, inf, "camera.near", status);
  check_finite(camera.far, "camera.far", status);
  if (!(camera.far > camera.near))
    throw Error(status, "camera.far",
                format_number(camera.far) + " is not greater than camera.near (" + format_number(camera.near) + ")");
}

void check_texture(const std::optional<TextureRef>& t, const std::string& path, Status status) {
  if (!t) return;
  if (t->file.empty()) throw Error(status, child(path, "uri"), "is empty (a texture needs an image file)");
  if (std::string_view(color_space_name(t->color_space)) == "unknown")
    throw Error(status, child(path, "color_space"), "is not one of \"srgb\", \"raw\"");
  if (std::string_view(wrap_name(t->wrap)) == "unknown")
    throw Error(status, child(path, "wrap"), "is not one of \"repeat\", \"clamp\", \"mirror\"");
  const std::string rows = child(path, "uv_transform");
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) check_finite(t->uv_rows[r][c], element(element(rows, r), c), status);
  const double det = static_cast<double>(t->uv_rows[0].x) * t->uv_rows[1].y -
                     static_cast<double>(t->uv_rows[0].y) * t->uv_rows[1].x;
  if (det == 0.0)
    throw Error(status, rows,
                "is singular (a e - b d = 0): it maps the whole surface onto a line or a point of the image");
}

// A name of `list`[index] (materials, meshes): not empty, not one that
// `seen` holds (which then holds it).
using SeenNames = std::unordered_map<std::string, std::size_t>;
void check_unique_name(const std::string& name, const char* list, std::size_t index, SeenNames& seen,
                       const char* empty_why, const char* what, Status status) {
  const std::string path = child(element(list, index), "name");
  if (name.empty()) throw Error(status, path, std::string("is empty (") + empty_why + ")");
  const auto [it, fresh] = seen.emplace(name, index);
  if (!fresh)
    throw Error(status, path,
                "\"" + name + "\" is also the name of " + element(list, it->second) + " (" + what +
                    " names must be unique)");
}

void check_materials(const std::vector<Material>& materials, Status status) {
  SeenNames seen;
  seen.reserve(materials.size());
  for (std::size_t i = 0; i < materials.size(); ++i) {
    const Material& m = materials[i];
    const std::string path = element("materials", i);
    check_unique_name(m.name, "materials", i, seen, "materials are referenced by name", "material", status);
    check_rgb(m.kd, 0.0f, 1.0f, child(path, "kd"), status);
    check_rgb(m.ks, 0.0f, 1.0f, child(path, "ks"), status);
    check_closed(m.n, 0.0f, inf, child(path, "n"), status);
    if (m.ka) check_rgb(*m.ka, 0.0f, 1.0f, child(path, "ka"), status);
    check_rgb(m.emission, 0.0f, inf, child(path, "emission"), status);
    // A grey reflect is the number form: named without a channel.
    if (m.reflect.r == m.reflect.g && m.reflect.g == m.reflect.b)
      check_closed(m.reflect.r, 0.0f, 1.0f, child(path, "reflect"), status);
    else
      check_rgb(m.reflect, 0.0f, 1.0f, child(path, "reflect"), status);
    check_closed(m.transmit, 0.0f, 1.0f, child(path, "transmit"), status);
    check_closed(m.ior, 1.0f, inf, child(path, "ior"), status);
    check_rgb(m.tint, 0.0f, 1.0f, child(path, "tint"), status);
    check_texture(m.kd_texture, child(path, "kd_texture"), status);
    check_texture(m.ks_texture, child(path, "ks_texture"), status);
    check_texture(m.n_texture, child(path, "n_texture"), status);
    check_texture(m.emission_texture, child(path, "emission_texture"), status);
  }
}

void check_direction(const glm::vec3& d, const std::string& path, Status status) {
  check_finite_vec3(d, path, status);
  const float length = glm::length(d);
  if (!(length > 0.0f)) throw Error(status, path, "is the zero vector (a direction needs a length)");
  if (std::fabs(length - 1.0f) > 1e-4f)
    throw Error(status, path, "is not a unit vector (its length is " + format_number(length) + ")");
}

void check_light_area(const Light& light, const std::string& path, Status status) {
  const std::string ap = child(path, "area");
  if (std::holds_alternative<DirectionalLight>(light.kind))
    throw Error(status, ap, "a directional light has no area (only point and spot lights do)");
  if (light.eye_space)
    throw Error(status, ap, "an eye-space light cannot have an area (give the light in world space)");
  check_finite_vec3(light.area->u, child(ap, "u"), status);
  check_finite_vec3(light.area->v, child(ap, "v"), status);
  const glm::vec3 n = glm::cross(light.area->u, light.area->v);
  if (!(glm::dot(n, n) > 0.0f))
    throw Error(status, ap, "u and v must span a surface (they are zero or parallel)");
}

void check_lights(const std::vector<Light>& lights, Status status) {
  for (std::size_t i = 0; i < lights.size(); ++i) {
    const Light& light = lights[i];
    const std::string path = element("lights", i);
    if (const auto* p = std::get_if<PointLight>(&light.kind)) {
      check_finite_vec3(p->position, child(path, "position"), status);
    } else if (const auto* d = std::get_if<DirectionalLight>(&light.kind)) {
      check_direction(d->direction, child(path, "direction"), status);
    } else if (const auto* s = std::get_if<SpotLight>(&light.kind)) {
      check_finite_vec3(s->position, child(path, "position"), status);
      check_direction(s->direction, child(path, "direction"), status);
      check_closed(s->cutoff, 0.0f, 90.0f, child(path, "cutoff"), status);
      check_closed(s->exponent, 0.0f, inf, child(path, "exponent"), status);
    }
    check_rgb(light.color, 0.0f, 1.0f, child(path, "color"), status);
    check_rgb(light.ambient, 0.0f, 1.0f, child(path, "ambient"), status);
    if (light.diffuse) check_rgb(*light.diffuse, 0.0f, 1.0f, child(path, "diffuse"), status);
    if (light.specular) check_rgb(*light.specular, 0.0f, 1.0f, child(path, "specular"), status);
    const std::string att = child(path, "attenuation");
    check_rgb(light.attenuation, 0.0f, inf, att, status);
    // OpenGL 2.1 section 2.14.1: the attenuation is 1/(kc + kl d + kq d^2).
    if (light.attenuation == glm::vec3(0.0f))
      throw Error(status, att, "[0, 0, 0] would divide by zero (give kc, kl or kq above 0)");
    if (light.falloff != Falloff::none && light.falloff != Falloff::linear)
      throw Error(status, child(path, "falloff"), "is not \"none\" or \"linear\"");
    if (light.area) check_light_area(light, path, status);
  }
}

// Finds the first non-finite value of a float array; only called once a
// branch-free pass has found one, so the common case stays a tight loop.
void check_finite_values(const float* values, std::size_t count, const std::string& path, Status status) {
  bool all_finite = true;
  for (std::size_t i = 0; i < count; ++i) all_finite &= is_finite_bits(values[i]);
  if (all_finite) return;
  for (std::size_t i = 0; i < count; ++i) check_finite(values[i], element(path, i), status);
}

// A material of `object` with a texture, if any (a texture needs uvs).
const Material* textured_material(const Object& object, const std::vector<Material>& materials) {
  for (const std::uint32_t m : object.materials)
    if (m < materials.size() && materials[m].textured()) return &materials[m];
  return nullptr;
}

// One (u, v) per corner when given.
void check_uvs(const Mesh& mesh, const std::string& mesh_path, Status status) {
  if (mesh.uvs.empty()) return;
  const std::string uvs = child(mesh_path, "uvs");
  if (mesh.uvs.size() != mesh.triangles.size() * 3)
    throw Error(status, uvs,
                std::to_string(mesh.uvs.size() * 2) + " values for " + std::to_string(mesh.triangles.size()) +
                    " triangles (give u, v for each of a triangle's three corners: " +
                    std::to_string(mesh.triangles.size() * 6) + " values, or none)");
  check_finite_values(reinterpret_cast<const float*>(mesh.uvs.data()), mesh.uvs.size() * 2, uvs, status);
}

void check_vertex_indices(const Mesh& mesh, const std::string& path, Status status) {
  const std::string triangles = child(path, "triangles");
  const std::uint32_t* indices = reinterpret_cast<const std::uint32_t*>(mesh.triangles.data());
  const std::size_t index_count = mesh.triangles.size() * 3;
  std::uint32_t max_index = 0;
  for (std::size_t i = 0; i < index_count; ++i) max_index = std::max(max_index, indices[i]);
  if (index_count == 0 || max_index < mesh.positions.size()) return;
  for (std::size_t i = 0; i < index_count; ++i)
    if (indices[i] >= mesh.positions.size())
      throw Error(status, element(triangles, i),
                  "vertex index " + std::to_string(indices[i]) + " is out of range (the mesh has " +
                      std::to_string(mesh.positions.size()) + " vertices)");
}

// The mesh's own arrays: finite values, indices in range, lengths that agree.
// Material slots are the object's business (check_slots).
void check_mesh_arrays(const Mesh& mesh, const std::string& path, Status status) {
  check_finite_values(reinterpret_cast<const float*>(mesh.positions.data()), mesh.positions.size() * 3,
                      child(path, "positions"), status);
  check_vertex_indices(mesh, path, status);
  if (!mesh.normals.empty()) {
    const std::string normals = child(path, "normals");
    if (mesh.normals.size() != mesh.positions.size())
      throw Error(status, normals,
                  std::to_string(mesh.normals.size() * 3) + " values for " +
                      std::to_string(mesh.positions.size() * 3) +
                      " position values (give one normal per vertex, or none)");
    check_finite_values(reinterpret_cast<const float*>(mesh.normals.data()), mesh.normals.size() * 3, normals, status);
  }
  check_uvs(mesh, path, status);
  if (!mesh.material_indices.empty() && mesh.material_indices.size() != mesh.triangles.size())
    throw Error(status, child(path, "material_indices"),
                std::to_string(mesh.material_indices.size()) + " values for " +
                    std::to_string(mesh.triangles.size()) + " triangles (give one per triangle, or none)");
}

std::uint32_t max_slot(const Mesh& mesh) {
  return mesh.material_indices.empty() ? 0u
                                       : *std::max_element(mesh.material_indices.begin(), mesh.material_indices.end());
}

// The object's own mesh: its arrays, its slots within the object's materials
// and uvs for a textured material.
void check_own_mesh(const Object& object, const std::string& object_path, const std::vector<Material>& materials,
                    Status status) {
  const Mesh& mesh = object.mesh;
  const std::string path = child(object_path, "mesh");
  check_mesh_arrays(mesh, path, status);
  if (mesh.uvs.empty() && !mesh.triangles.empty())
    if (const Material* m = textured_material(object, materials))
      throw Error(status, child(path, "uvs"),
                  "required but missing: material \"" + m->name +
                      "\" has a texture, which needs per-corner UV coordinates");
  if (max_slot(mesh) < object.materials.size()) return;
  const std::string slots = child(path, "material_indices");
  for (std::size_t i = 0; i < mesh.material_indices.size(); ++i)
    if (mesh.material_indices[i] >= object.materials.size())
      throw Error(status, element(slots, i),
                  "material slot " + std::to_string(mesh.material_indices[i]) +
                      " is out of range (the object lists " + std::to_string(object.materials.size()) +
                      " materials)");
}

// An instance: a shared mesh in range, no mesh of its own, enough materials
// for the shared mesh's slots and uvs for a textured one.
void check_instance(const Object& object, const std::string& path, const std::vector<SharedMesh>* meshes,
                    const std::vector<Material>& materials, Status status) {
  const std::uint32_t k = *object.instance_of;
  if (!object.mesh.positions.empty() || !object.mesh.triangles.empty())
    throw Error(status, child(path, "mesh"), "is given with instance_of (an instance has no mesh of its own)");
  if (!meshes) return;  // an edit of one object: the session checks the mesh index
  if (k >= meshes->size())
    throw Error(status, child(path, "instance_of"),
                "mesh index " + std::to_string(k) + " is out of range (the scene has " +
                    std::to_string(meshes->size()) + " shared meshes)");
  const SharedMesh& shared = (*meshes)[k];
  const std::string list = object.materials.size() == 1 ? child(path, "material") : child(path, "materials");
  if (max_slot(shared.mesh) >= object.materials.size())
    throw Error(status, list,
                "mesh \"" + shared.name + "\" uses material slot " + std::to_string(max_slot(shared.mesh)) +
                    ", but the object lists " + std::to_string(object.materials.size()) + " materials");
  if (shared.mesh.uvs.empty() && !shared.mesh.triangles.empty())
    if (const Material* m = textured_material(object, materials))
      throw Error(status, list,
                  "material \"" + m->name + "\" has a texture, but mesh \"" + shared.name +
                      "\" has no per-corner UV coordinates");
}

void check_object(const Object& object, std::size_t index, const std::vector<Material>& materials,
                  const std::vector<SharedMesh>* meshes, Status status) {
  const std::string path = element("objects", index);
  if (object.materials.empty())
    throw Error(status, child(path, "material"), "required but missing (every object needs a material)");
  for (std::size_t k = 0; k < object.materials.size(); ++k) {
    if (object.materials[k] >= materials.size())
      throw Error(status,
                  object.materials.size() == 1 ? child(path, "material") : element(child(path, "materials"), k),
                  "material index " + std::to_string(object.materials[k]) + " is out of range (the scene has " +
                      std::to_string(materials.size()) + " materials)");
  }
  const std::string transform = child(path, "transform");
  check_affine(object.world_from_object, transform, status);
  const glm::mat3 a(object.world_from_object);
  const float scale = glm::length(a[0]) * glm::length(a[1]) * glm::length(a[2]);
  // Normals go through the inverse transpose, which needs an inverse.
  if (!(std::fabs(glm::determinant(a)) > 1e-9f * scale))
    throw Error(status, transform, "is singular (its 3x3 part has no inverse, so normals cannot be transformed)");
  if (object.instance_of)
    check_instance(object, path, meshes, materials, status);
  else
    check_own_mesh(object, path, materials, status);
}

// A shared mesh: a unique name, arrays checked once for all its instances.
void check_shared_mesh(const SharedMesh& mesh, std::size_t index, SeenNames& seen, Status status) {
  check_unique_name(mesh.name, "meshes", index, seen, "instances name their mesh", "mesh", status);
  check_mesh_arrays(mesh.mesh, element("meshes", index), status);
}

void check_shared_meshes(const std::vector<SharedMesh>& meshes, Status status) {
  SeenNames seen;
  for (std::size_t i = 0; i < meshes.size(); ++i) check_shared_mesh(meshes[i], i, seen, status);
}

void check_objects(const Scene& scene, Status status) {
  check_shared_meshes(scene.meshes, status);
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    check_object(scene.objects[i], i, scene.materials, &scene.meshes, status);
}

void check_radiosity(const RadiositySettings& r, Status status) {
  const std::string path = "render.radiosity";
  check_closed(r.max_patch_size, 0.0f, inf, child(path, "max_patch_size"), status);
  check_open(r.tolerance, 0.0f, inf, child(path, "tolerance"), status);
  check_int_at_least(r.max_iterations, 1, child(path, "max_iterations"), status);
  // Bounds that keep the mesh's size and the solve's time finite: a link
  // error towards 0 refines every link down to max_levels; each level can
  // quadruple the elements of a patch; a cluster opened within less than its
  // own radius would be linked through itself; the visibility test traces
  // at most 64 rays (8 x 8) per link.
  check_closed(r.link_error, 0.001f, 1.0f, child(path, "link_error"), status);
  check_int_in(r.max_levels, 0, 10, child(path, "max_levels"), status);
  check_closed(r.cluster_distance, 1.0f, 100.0f, child(path, "cluster_distance"), status);
  check_int_in(r.visibility_rays, 1, 64, child(path, "visibility_rays"), status);
}

void check_render(const RenderSettings& render, Status status) {
  if (std::string_view(method_name(render.method)) == "unknown")
    throw Error(status, "render.method", "is not one of \"raster\", \"raytrace\", \"radiosity\"");
  if (std::string_view(model_name(render.model)) == "unknown")
    throw Error(status, "render.model", "is not one of \"phong\", \"opengl\"");
  if (std::string_view(shading_name(render.shading)) == "unknown")
    throw Error(status, "render.shading", "is not one of \"flat\", \"gouraud\", \"phong\"");
  if (std::string_view(normal_weighting_name(render.normal_weighting)) == "unknown")
    throw Error(status, "render.normal_weighting", "is not one of \"equal\", \"area\", \"angle\"");
  check_int_at_least(render.samples, 1, "render.samples", status);
  check_int_at_least(render.max_depth, 0, "render.max_depth", status);
  check_int_at_least(render.threads, 0, "render.threads", status);
  check_int_in(render.area_samples, 1, 64, "render.area_samples", status);
  check_radiosity(render.radiosity, status);
}

// The region lies inside the image (after any resolution override).
void check_region(const Scene& scene, Status status) {
  if (!scene.render.region) return;
  const PixelRegion& r = *scene.render.region;
  const Camera& c = scene.camera;
  check_int_at_least(r.x, 0, "render.region.x", status);
  check_int_at_least(r.y, 0, "render.region.y", status);
  check_int_at_least(r.width, 1, "render.region.width", status);
  check_int_at_least(r.height, 1, "render.region.height", status);
  const auto image = " the " + std::to_string(c.width) + " x " + std::to_string(c.height) + " image";
  if (static_cast<long long>(r.x) + r.width > c.width)
    throw Error(status, "render.region",
                "columns " + std::to_string(r.x) + " to " + std::to_string(static_cast<long long>(r.x) + r.width - 1) +
                    " reach past the right edge of" + image);
  if (static_cast<long long>(r.y) + r.height > c.height)
    throw Error(status, "render.region",
                "rows " + std::to_string(r.y) + " to " + std::to_string(static_cast<long long>(r.y) + r.height - 1) +
                    " reach past the bottom edge of" + image);
}

}  // namespace

void validate_scene(const Scene& scene, Status status) {
  check_version(scene.version, status);
  check_camera(scene.camera, status);
  check_rgb(scene.ambient, 0.0f, 1.0f, "ambient", status);
  check_rgb(scene.background, 0.0f, 1.0f, "background", status);
  check_materials(scene.materials, status);
  check_lights(scene.lights, status);
  check_objects(scene, status);
  check_render(scene.render, status);
  check_region(scene, status);
  // A rough floor on what any method needs for the image: an RGBA float
  // (16 bytes) per sample. Checked here so an oversized resolution fails when
  // the scene is read, before a renderer allocates anything.
  const Camera& c = scene.camera;
  check_memory(static_cast<std::uint64_t>(c.width) * static_cast<std::uint64_t>(c.height),
               16ull * static_cast<std::uint64_t>(scene.render.samples), "camera.resolution",
               "a " + std::to_string(c.width) + "x" + std::to_string(c.height) + " image at " +
                   std::to_string(scene.render.samples) + " samples per pixel (16 bytes per sample)");
}

}  // namespace scene_detail

void validate_scene(const Scene& scene) { scene_detail::validate_scene(scene, Status::invalid_argument); }

ValidScene::ValidScene(Scene scene, Status status) : scene_(std::move(scene)) {
  scene_detail::validate_scene(scene_, status);
}

void validate_object(const Object& object, std::size_t index, const std::vector<Material>& materials) {
  scene_detail::check_object(object, index, materials, nullptr, Status::invalid_argument);
}

void validate_object(const Object& object, std::size_t index, const std::vector<Material>& materials,
                     const std::vector<SharedMesh>& meshes) {
  scene_detail::check_object(object, index, materials, &meshes, Status::invalid_argument);
}

void validate_shared_mesh(const SharedMesh& mesh, std::size_t index, const std::vector<SharedMesh>& meshes) {
  scene_detail::SeenNames seen;
  for (std::size_t i = 0; i < meshes.size(); ++i) seen.emplace(meshes[i].name, i);
  scene_detail::check_shared_mesh(mesh, index, seen, Status::invalid_argument);
}

Scene scene_without_objects(const Scene& scene) {
  Scene copy;
  copy.version = scene.version;
  copy.camera = scene.camera;
  copy.ambient = scene.ambient;
  copy.background = scene.background;
  copy.materials = scene.materials;
  copy.lights = scene.lights;
  copy.render = scene.render;
  return copy;
}

}  // namespace illum
