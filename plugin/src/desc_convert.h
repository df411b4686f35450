#pragma once
// Conversions between illum.h's description structs and the core's scene
// types. Functions taking a desc check only what the conversion itself
// needs (enum values, 0/1 flags, NULL arrays, sizes, a finite matrix or
// direction) and name the field ("desc.triangles"); every value is then
// checked once, by the Session's edit methods, with the messages of a scene
// file ("objects[2].mesh.triangles[17]").
#include <cstddef>
#include <optional>

#include "core/scene/scene.h"
#include "illum/illum.h"

namespace illum::abi {

Camera camera_from_desc(const IllumCameraDesc& desc);
// Writes every field but struct_size.
void desc_from_camera(const Camera& camera, IllumCameraDesc& desc);

Material material_from_desc(const IllumMaterialDesc& desc);
void desc_from_material(const Material& material, IllumMaterialDesc& desc);  // name = NULL

Light light_from_desc(const IllumLightDesc& desc);
void desc_from_light(const Light& light, IllumLightDesc& desc);

// The arrays copied as they are: the Session's add_object / set_object_mesh
// check their values (indices, finiteness) with the scene format's messages.
Object object_from_desc(const IllumMeshDesc& desc);
// Instancing: the mesh of a desc (name and arrays) as a shared mesh, and an
// instance desc as an object (`path` names it in messages: "descs[3]").
SharedMesh shared_mesh_from_desc(const IllumMeshDesc& desc);
Object instance_from_desc(const IllumInstanceDesc& desc, const std::string& path);

// Keeps the fields of `current` that the struct does not carry.
RenderSettings settings_from_desc(const IllumRenderSettings& desc, const RenderSettings& current);
void desc_from_settings(const RenderSettings& settings, IllumRenderSettings& desc);

// Enum values; -1 (the *_DEFAULT value) gives nullopt when allow_default.
std::optional<Method> method_from(int value, const char* argument, bool allow_default);
std::optional<Model> model_from(int value, const char* argument, bool allow_default);
std::optional<Shading> shading_from(int value, const char* argument, bool allow_default);


}  // namespace illum::abi
