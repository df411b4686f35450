// Scenes: creation, loading, saving, the description structs, additions and
// edits. Every entry point runs inside guarded(): see abi_support.h.
#include <string>
#include <vector>

#include "abi_support.h"
#include "core/scene/default_scene.h"
#include "core/scene/scene_io.h"
#include "desc_convert.h"

using namespace illum;
using namespace illum::abi;

namespace {

// Runs `body(session)` on the live scene behind `handle` as one read
// (Session::read: a render of it in flight on another thread finishes first).
template <class Body>
void with_session(IllumScene handle, Body&& body) {
  find_scene(handle)->session.read([&](Session& s) { body(s); });
}

// The same for an edit made of a read and a change (Session::edit: a render
// in flight on another thread is interrupted rather than waited for).
template <class Body>
void with_edit(IllumScene handle, Body&& body) {
  find_scene(handle)->session.edit([&](Session& s) { body(s); });
}

// The scene is validated once: by the reader for a file, here otherwise
// (ValidScene's constructor), and the session adopts it.
void new_scene(IllumScene* out, ValidScene scene) {
  require_pointer(out, "out_scene");
  *out = nullptr;
  auto object = std::make_unique<IllumSceneObject>();
  object->session.replace_scene(std::move(scene));
  *out = register_scene(std::move(object));
}

}  // namespace

extern "C" {

ILLUM_API IllumStatus illum_new_scene(IllumScene* out_scene) {
  return guarded("illum_new_scene", [&] { new_scene(out_scene, ValidScene(Scene{})); });
}

ILLUM_API IllumStatus illum_load_scene(const char* path, IllumScene* out_scene) {
  return guarded("illum_load_scene", [&] {
    require_pointer(out_scene, "out_scene");
    *out_scene = nullptr;
    require_pointer(path, "path");
    new_scene(out_scene, read_scene_file(path));
  });
}

ILLUM_API IllumStatus illum_new_default_scene(IllumScene* out_scene) {
  return guarded("illum_new_default_scene", [&] { new_scene(out_scene, ValidScene(make_default_scene())); });
}

ILLUM_API IllumStatus illum_release_scene(IllumScene scene) {
  return guarded("illum_release_scene", [&] { unregister_scene(scene); });
}

ILLUM_API IllumStatus illum_save_scene(IllumScene scene, const char* path, int binary_buffers) {
  return guarded("illum_save_scene", [&] {
    require_pointer(path, "path");
    if (binary_buffers != 0 && binary_buffers != 1)
      throw Error(Status::invalid_argument, "binary_buffers", "must be 0 or 1, got " + std::to_string(binary_buffers));
    with_session(scene, [&](Session& s) {
      SceneWriteOptions options;
      options.binary_buffers = binary_buffers == 1;
      write_scene_file(s.scene(), path, options);
    });
  });
}

// ---- defaults: the core's own defaults, so the two never disagree --------

ILLUM_API void illum_init_camera_desc(IllumCameraDesc* desc) {
  if (!start_desc(desc)) return;
  desc_from_camera(Camera{}, *desc);
}

ILLUM_API void illum_init_world_desc(IllumWorldDesc* desc) {
  if (!start_desc(desc)) return;
  const Scene defaults;
  store_vec3(defaults.ambient, desc->ambient);
  store_vec3(defaults.background, desc->background);
}

ILLUM_API void illum_init_material_desc(IllumMaterialDesc* desc) {
  if (!start_desc(desc)) return;
  desc_from_material(Material{}, *desc);
}

ILLUM_API void illum_init_light_desc(IllumLightDesc* desc) {
  if (!start_desc(desc)) return;
  desc_from_light(Light{}, *desc);
}

ILLUM_API void illum_init_mesh_desc(IllumMeshDesc* desc) {
  if (!start_desc(desc)) return;
  rows_from_matrix(Object{}.world_from_object, desc->world_from_object);
}

ILLUM_API void illum_init_render_settings(IllumRenderSettings* settings) {
  if (!start_desc(settings)) return;
  desc_from_settings(RenderSettings{}, *settings);
}

ILLUM_API void illum_init_scene_info(IllumSceneInfo* info) {
  if (!start_desc(info)) return;
}

// ---- camera, world, settings --------------------------------------------
// Values are validated by the Session's edits (core/render/session.h), with
// the scene format's messages; the ABI converts and looks handles up.

ILLUM_API IllumStatus illum_set_camera(IllumScene scene, const IllumCameraDesc* desc) {
  return guarded("illum_set_camera", [&] {
    check_desc(desc, "IllumCameraDesc", "desc", "illum_init_camera_desc");
    const Camera camera = camera_from_desc(*desc);
    find_scene(scene)->session.set_camera(camera);
  });
}

ILLUM_API IllumStatus illum_get_camera(IllumScene scene, IllumCameraDesc* desc) {
  return guarded("illum_get_camera", [&] {
    check_desc(desc, "IllumCameraDesc", "desc", "illum_init_camera_desc");
    with_session(scene, [&](Session& s) { desc_from_camera(s.scene().camera, *desc); });
  });
}

ILLUM_API IllumStatus illum_set_world(IllumScene scene, const IllumWorldDesc* desc) {
  return guarded("illum_set_world", [&] {
    check_desc(desc, "IllumWorldDesc", "desc", "illum_init_world_desc");
    find_scene(scene)->session.set_ambient(vec3_from(desc->ambient), vec3_from(desc->background));
  });
}

ILLUM_API IllumStatus illum_set_render_settings(IllumScene scene, const IllumRenderSettings* settings) {
  return guarded("illum_set_render_settings", [&] {
    check_desc(settings, "IllumRenderSettings", "settings", "illum_init_render_settings");
    with_edit(scene, [&](Session& s) { s.set_render_settings(settings_from_desc(*settings, s.scene().render)); });
  });
}

ILLUM_API IllumStatus illum_get_render_settings(IllumScene scene, IllumRenderSettings* settings) {
  return guarded("illum_get_render_settings", [&] {
    check_desc(settings, "IllumRenderSettings", "settings", "illum_init_render_settings");
    with_session(scene, [&](Session& s) { desc_from_settings(s.scene().render, *settings); });
  });
}

// ---- materials, lights, meshes -------------------------------------------

ILLUM_API IllumStatus illum_add_material(IllumScene scene, const IllumMaterialDesc* desc, uint32_t* out_index) {
  return guarded("illum_add_material", [&] {
    check_desc(desc, "IllumMaterialDesc", "desc", "illum_init_material_desc");
    const std::size_t index = find_scene(scene)->session.add_material(material_from_desc(*desc));
    if (out_index) *out_index = static_cast<uint32_t>(index);
  });
}

ILLUM_API IllumStatus illum_get_material(IllumScene scene, uint32_t index, IllumMaterialDesc* desc) {
  return guarded("illum_get_material", [&] {
    check_desc(desc, "IllumMaterialDesc", "desc", "illum_init_material_desc");
    with_session(scene, [&](Session& s) {
      check_item_index(index, s.scene().materials.size(), "materials");
      desc_from_material(s.scene().materials[index], *desc);
    });
  });
}

ILLUM_API IllumStatus illum_set_material(IllumScene scene, uint32_t index, const IllumMaterialDesc* desc) {
  return guarded("illum_set_material", [&] {
    check_desc(desc, "IllumMaterialDesc", "desc", "illum_init_material_desc");
    // A NULL name keeps the material's own (what illum_get_material gives).
    IllumMaterialDesc named = *desc;
    static const char placeholder[] = "?";
    if (!named.name) named.name = placeholder;
    Material material = material_from_desc(named);
    with_edit(scene, [&](Session& s) {
      check_item_index(index, s.scene().materials.size(), "materials");
      if (!desc->name) material.name = s.scene().materials[index].name;
      s.set_material(index, std::move(material));
    });
  });
}

ILLUM_API IllumStatus illum_add_light(IllumScene scene, const IllumLightDesc* desc, uint32_t* out_index) {
  return guarded("illum_add_light", [&] {
    check_desc(desc, "IllumLightDesc", "desc", "illum_init_light_desc");
    const std::size_t index = find_scene(scene)->session.add_light(light_from_desc(*desc));
    if (out_index) *out_index = static_cast<uint32_t>(index);
  });
}

ILLUM_API IllumStatus illum_set_light(IllumScene scene, uint32_t index, const IllumLightDesc* desc) {
  return guarded("illum_set_light", [&] {
    check_desc(desc, "IllumLightDesc", "desc", "illum_init_light_desc");
    find_scene(scene)->session.set_light(index, light_from_desc(*desc));
  });
}

ILLUM_API IllumStatus illum_add_mesh(IllumScene scene, const IllumMeshDesc* desc, uint32_t* out_index) {
  return guarded("illum_add_mesh", [&] {
    check_desc(desc, "IllumMeshDesc", "desc", "illum_init_mesh_desc");
    const std::shared_ptr<IllumSceneObject> object = find_scene(scene);
    const std::size_t index = object->session.add_object(object_from_desc(*desc));
    if (out_index) *out_index = static_cast<uint32_t>(index);
  });
}

ILLUM_API IllumStatus illum_set_mesh_transform(IllumScene scene, uint32_t index, const float world_from_object[16]) {
  return guarded("illum_set_mesh_transform", [&] {
    const glm::mat4 m = matrix_from_rows(world_from_object, "world_from_object");
    find_scene(scene)->session.set_object_transform(index, m);
  });
}

ILLUM_API IllumStatus illum_set_mesh(IllumScene scene, uint32_t index, const IllumMeshDesc* desc) {
  return guarded("illum_set_mesh", [&] {
    check_desc(desc, "IllumMeshDesc", "desc", "illum_init_mesh_desc");
    with_edit(scene, [&](Session& s) {
      check_item_index(index, s.scene().objects.size(), "objects");
      // desc.name is optional here: NULL keeps the object's name.
      IllumMeshDesc named = *desc;
      if (named.name == nullptr) named.name = s.scene().objects[index].name.c_str();
      s.set_object_mesh(index, object_from_desc(named));
    });
  });
}

ILLUM_API IllumStatus illum_add_shared_mesh(IllumScene scene, const IllumMeshDesc* desc, uint32_t* out_index) {
  return guarded("illum_add_shared_mesh", [&] {
    check_desc(desc, "IllumMeshDesc", "desc", "illum_init_mesh_desc");
    const std::size_t index = find_scene(scene)->session.add_shared_mesh(shared_mesh_from_desc(*desc));
    if (out_index) *out_index = static_cast<uint32_t>(index);
  });
}

ILLUM_API void illum_init_instance_desc(IllumInstanceDesc* desc) {
  if (!start_desc(desc)) return;
  rows_from_matrix(Object{}.world_from_object, desc->world_from_object);
}

ILLUM_API IllumStatus illum_add_instances(IllumScene scene, const IllumInstanceDesc* descs, uint32_t count,
                                          uint32_t* out_first_index) {
  return guarded("illum_add_instances", [&] {
    if (count > 0) require_pointer(descs, "descs");
    std::vector<Object> objects;
    objects.reserve(count);
    for (uint32_t i = 0; i < count; ++i) {
      const std::string path = "descs[" + std::to_string(i) + "]";
      check_desc(&descs[i], "IllumInstanceDesc", path.c_str(), "illum_init_instance_desc");
      objects.push_back(instance_from_desc(descs[i], path));
    }
    const std::size_t first = find_scene(scene)->session.add_objects(std::move(objects));
    if (out_first_index) *out_first_index = static_cast<uint32_t>(first);
  });
}

ILLUM_API IllumStatus illum_get_scene_info(IllumScene scene, IllumSceneInfo* info) {
  return guarded("illum_get_scene_info", [&] {
    check_desc(info, "IllumSceneInfo", "info", "illum_init_scene_info");
    with_session(scene, [&](Session& s) {
      const SceneSummary summary = summarize_scene(s.scene());
      info->object_count = static_cast<uint32_t>(summary.objects);
      info->material_count = static_cast<uint32_t>(summary.materials);
      info->light_count = static_cast<uint32_t>(summary.lights);
      info->vertex_count = summary.vertices;
      info->triangle_count = summary.triangles;
      // Degenerate triangles are found when the world-space geometry is built.
      info->degenerate_triangle_count = s.geometry().degenerate_triangles;
      store_vec3(summary.bounds_min, info->bounds_min);
      store_vec3(summary.bounds_max, info->bounds_max);
    });
  });
}

}  // extern "C"
