#pragma once
// Image textures and per-corner UVs between the C ABI's descs and the scene
// (issue 14): the IllumTextureDesc fields of IllumMaterialDesc and
// IllumMeshDesc::uvs. desc_convert.cpp calls these for every material and
// mesh.
#include "core/scene/scene.h"
#include "illum/illum.h"

namespace illum::abi {

// The four textures of `d` into `m`. Throws Error(invalid_argument,
// "desc.kd_texture.color_space", ...) for an unknown enum value and
// Error(io_error, "desc.kd_texture.file", ...) for a file that does not exist.
void textures_from_desc(const IllumMaterialDesc& d, Material& m);
// `m`'s textures into `d`; the files point into `m` (valid while it is).
void desc_from_textures(const Material& m, IllumMaterialDesc& d);
// d.uvs (6 floats per triangle, checked finite) into mesh.uvs; none when NULL.
void uvs_from_desc(const IllumMeshDesc& d, Mesh& mesh);

}  // namespace illum::abi
