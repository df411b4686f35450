#include "texture_desc.h"

#include <cmath>
#include <filesystem>
#include <string>

#include "core/util/error.h"
#include "core/util/memory_limit.h"

namespace illum::abi {
namespace {

struct Slot {
  const char* name;
  std::optional<TextureRef> Material::*texture;
  IllumTextureDesc IllumMaterialDesc::*desc;
  IllumUvTransform IllumMaterialDesc::*transform;
  const char* transform_name;  // its `set` field, for messages
};

constexpr Slot kSlots[] = {
    {"desc.kd_texture", &Material::kd_texture, &IllumMaterialDesc::kd_texture, &IllumMaterialDesc::kd_uv_transform,
     "desc.kd_uv_transform.set"},
    {"desc.ks_texture", &Material::ks_texture, &IllumMaterialDesc::ks_texture, &IllumMaterialDesc::ks_uv_transform,
     "desc.ks_uv_transform.set"},
    {"desc.n_texture", &Material::n_texture, &IllumMaterialDesc::n_texture, &IllumMaterialDesc::n_uv_transform,
     "desc.n_uv_transform.set"},
    {"desc.emission_texture", &Material::emission_texture, &IllumMaterialDesc::emission_texture,
     &IllumMaterialDesc::emission_uv_transform, "desc.emission_uv_transform.set"},
};

// The transform's rows into the texture (the scene's validation checks
// them, naming materials[i].<slot>.uv_transform).
void uv_rows_from(const IllumUvTransform& t, const char* argument, TextureRef& ref) {
  if (t.set == 0) return;
  if (t.set != 1) throw Error(Status::invalid_argument, argument, std::to_string(t.set) + " is not 0 or 1");
  ref.uv_rows[0] = glm::vec3(t.m[0], t.m[1], t.m[2]);
  ref.uv_rows[1] = glm::vec3(t.m[3], t.m[4], t.m[5]);
}

void uv_transform_from(const TextureRef* ref, IllumUvTransform& out) {
  out.set = ref != nullptr && ref->has_uv_transform() ? 1 : 0;
  const TextureRef identity;
  const glm::vec3(&rows)[2] = ref != nullptr ? ref->uv_rows : identity.uv_rows;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) out.m[r * 3 + c] = rows[r][c];
}

std::optional<TextureRef> texture_from(const IllumTextureDesc& t, const std::string& path) {
  if (t.file == nullptr || *t.file == '\0') return std::nullopt;
  TextureRef ref;
  ref.file = t.file;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(ref.file, ec))
    throw Error(Status::io_error, path + ".file", "\"" + ref.file + "\" does not exist or is not a file");
  switch (t.color_space) {
    case ILLUM_COLOR_SPACE_SRGB: ref.color_space = TextureRef::ColorSpace::srgb; break;
    case ILLUM_COLOR_SPACE_RAW: ref.color_space = TextureRef::ColorSpace::raw; break;
    default:
      throw Error(Status::invalid_argument, path + ".color_space",
                  std::to_string(t.color_space) + " is not one of 0 (srgb), 1 (raw)");
  }
  switch (t.wrap) {
    case ILLUM_WRAP_REPEAT: ref.wrap = TextureRef::Wrap::repeat; break;
    case ILLUM_WRAP_CLAMP: ref.wrap = TextureRef::Wrap::clamp; break;
    case ILLUM_WRAP_MIRROR: ref.wrap = TextureRef::Wrap::mirror; break;
    default:
      throw Error(Status::invalid_argument, path + ".wrap",
                  std::to_string(t.wrap) + " is not one of 0 (repeat), 1 (clamp), 2 (mirror)");
  }
  return ref;
}

}  // namespace

void textures_from_desc(const IllumMaterialDesc& d, Material& m) {
  for (const Slot& s : kSlots) {
    std::optional<TextureRef>& texture = m.*(s.texture);
    texture = texture_from(d.*(s.desc), s.name);
    if (texture) uv_rows_from(d.*(s.transform), s.transform_name, *texture);
  }
}

void desc_from_textures(const Material& m, IllumMaterialDesc& d) {
  for (const Slot& s : kSlots) {
    const std::optional<TextureRef>& t = m.*(s.texture);
    IllumTextureDesc& out = d.*(s.desc);
    out.file = t ? t->file.c_str() : nullptr;
    out.color_space = t && t->color_space == TextureRef::ColorSpace::raw ? ILLUM_COLOR_SPACE_RAW
                                                                          : ILLUM_COLOR_SPACE_SRGB;
    uv_transform_from(t ? &*t : nullptr, d.*(s.transform));
    out.wrap = !t ? ILLUM_WRAP_REPEAT
               : t->wrap == TextureRef::Wrap::clamp  ? ILLUM_WRAP_CLAMP
               : t->wrap == TextureRef::Wrap::mirror ? ILLUM_WRAP_MIRROR
                                                     : ILLUM_WRAP_REPEAT;
  }
}

void uvs_from_desc(const IllumMeshDesc& d, Mesh& mesh) {
  mesh.uvs.clear();
  if (d.uvs == nullptr) return;
  const std::size_t corners = static_cast<std::size_t>(d.triangle_count) * 3;
  check_memory(corners, sizeof(glm::vec2), "desc.uvs", "copying the mesh's uvs");
  mesh.uvs.resize(corners);
  for (std::size_t i = 0; i < corners; ++i) {
    const float u = d.uvs[2 * i], v = d.uvs[2 * i + 1];
    if (!std::isfinite(u) || !std::isfinite(v))
      throw Error(Status::invalid_argument, "desc.uvs[" + std::to_string(std::isfinite(u) ? 2 * i + 1 : 2 * i) + "]",
                  "is not a finite number");
    mesh.uvs[i] = {u, v};
  }
}

}  // namespace illum::abi
