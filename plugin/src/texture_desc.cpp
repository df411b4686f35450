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
};

constexpr Slot kSlots[] = {
    {"desc.kd_texture", &Material::kd_texture, &IllumMaterialDesc::kd_texture},
    {"desc.ks_texture", &Material::ks_texture, &IllumMaterialDesc::ks_texture},
    {"desc.n_texture", &Material::n_texture, &IllumMaterialDesc::n_texture},
    {"desc.emission_texture", &Material::emission_texture, &IllumMaterialDesc::emission_texture},
};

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
  for (const Slot& s : kSlots) m.*(s.texture) = texture_from(d.*(s.desc), s.name);
}

void desc_from_textures(const Material& m, IllumMaterialDesc& d) {
  for (const Slot& s : kSlots) {
    const std::optional<TextureRef>& t = m.*(s.texture);
    IllumTextureDesc& out = d.*(s.desc);
    out.file = t ? t->file.c_str() : nullptr;
    out.color_space = t && t->color_space == TextureRef::ColorSpace::raw ? ILLUM_COLOR_SPACE_RAW
                                                                          : ILLUM_COLOR_SPACE_SRGB;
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
