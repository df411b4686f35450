#pragma once
// Conversions between illum.h's description structs and the core's scene
// types. Functions taking a desc check what only the C side can get wrong
// (enum values, NULL arrays, index bounds of the raw arrays, NaN) and name
// the field ("desc.triangles[17]"); the value ranges are then checked by
// validate_scene like those of a scene file.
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

// `scene_materials` is how many materials the scene has: desc.materials must
// index into them.
Object object_from_desc(const IllumMeshDesc& desc, std::size_t scene_materials);

// Keeps the fields of `current` that the struct does not carry.
RenderSettings settings_from_desc(const IllumRenderSettings& desc, const RenderSettings& current);
void desc_from_settings(const RenderSettings& settings, IllumRenderSettings& desc);

// Enum values; -1 (the *_DEFAULT value) gives nullopt when allow_default.
std::optional<Method> method_from(int value, const char* argument, bool allow_default);
std::optional<Model> model_from(int value, const char* argument, bool allow_default);
std::optional<Shading> shading_from(int value, const char* argument, bool allow_default);


}  // namespace illum::abi
