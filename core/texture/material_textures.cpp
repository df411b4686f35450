#include "core/texture/material_textures.h"

#include <string>

#include "core/image/oiio_module.h"
#include "core/util/error.h"

namespace illum {
namespace {

TextureQuery::Wrap query_wrap(TextureRef::Wrap w) {
  switch (w) {
    case TextureRef::Wrap::clamp: return TextureQuery::Wrap::clamp;
    case TextureRef::Wrap::mirror: return TextureQuery::Wrap::mirror;
    case TextureRef::Wrap::repeat: break;
  }
  return TextureQuery::Wrap::repeat;
}

// The footprint in the image's coordinates: the point through the whole
// (u, v) transform, the axes (derivatives) through its 2 x 2 part.
TextureFootprint transformed(const TextureFootprint& f, const glm::vec3 (&rows)[2]) {
  const auto linear = [&](const glm::vec2& d) {
    return glm::vec2(rows[0].x * d.x + rows[0].y * d.y, rows[1].x * d.x + rows[1].y * d.y);
  };
  TextureFootprint out;
  out.uv = linear(f.uv) + glm::vec2(rows[0].z, rows[1].z);
  out.duv_dx = linear(f.duv_dx);
  out.duv_dy = linear(f.duv_dy);
  return out;
}

}  // namespace

MaterialTextures::MaterialTextures(const Scene& scene) : modulate_emission_(scene.render.model == Model::opengl) {
  slots_.resize(scene.materials.size());
  for (std::size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& m = scene.materials[i];
    const std::pair<const std::optional<TextureRef>*, Slot*> refs[] = {{&m.kd_texture, &slots_[i].kd},
                                                                       {&m.ks_texture, &slots_[i].ks},
                                                                       {&m.n_texture, &slots_[i].n},
                                                                       {&m.emission_texture, &slots_[i].emission}};
    const char* keys[] = {"kd_texture", "ks_texture", "n_texture", "emission_texture"};
    for (int k = 0; k < 4; ++k) {
      const std::optional<TextureRef>& ref = *refs[k].first;
      if (!ref) continue;
      const std::string path = "materials[" + std::to_string(i) + "]." + keys[k];
      const std::string what = "material \"" + m.name + "\": the texture \"" + ref->file + "\"";
      if (backend_ == nullptr) backend_ = &oiio_textures(path, "read " + what);
      std::string why;
      Slot& slot = *refs[k].second;
      slot.texture = backend_->open(ref->file, ref->color_space == TextureRef::ColorSpace::srgb, why);
      if (slot.texture == nullptr) throw Error(Status::io_error, path, what + " cannot be used: " + why);
      slot.wrap = query_wrap(ref->wrap);
      slot.transformed = ref->has_uv_transform();
      slot.uv_rows[0] = ref->uv_rows[0];
      slot.uv_rows[1] = ref->uv_rows[1];
      float mean[3];
      backend_->mean(slot.texture, mean);
      slot.mean = Rgb(mean[0], mean[1], mean[2]);
      slots_[i].any = any_ = true;
    }
  }
}

TriangleUvMap MaterialTextures::triangle_map(const SceneGeometry& g, std::uint32_t instance, std::uint32_t t) {
  const std::array<glm::vec3, 3> p = g.triangle_positions(instance, t);
  const std::array<glm::vec2, 3> uv = g.triangle_uvs(instance, t);
  return TriangleUvMap(p[0], p[1], p[2], uv[0], uv[1], uv[2]);
}

Rgb MaterialTextures::lookup(const Slot& slot, const TextureFootprint& surface) const {
  const TextureFootprint f = slot.transformed ? transformed(surface, slot.uv_rows) : surface;
  // OpenImageIO's t runs down from the image's top; v runs up from its bottom.
  TextureQuery q;
  q.s = f.uv.x;
  q.t = 1.0f - f.uv.y;
  q.dsdx = f.duv_dx.x;
  q.dtdx = -f.duv_dx.y;
  q.dsdy = f.duv_dy.x;
  q.dtdy = -f.duv_dy.y;
  q.wrap = slot.wrap;
  float rgb[3];
  backend_->lookup(slot.texture, q, rgb);
  return Rgb(rgb[0], rgb[1], rgb[2]);
}

const Material& MaterialTextures::at(const std::vector<Material>& materials, std::uint32_t material,
                                     const TextureFootprint& f, TexturedMaterial& scratch) const {
  const Material& base = materials[material];
  if (!textured(material)) return base;
  if (scratch.index != material) {
    scratch.material = base;
    scratch.index = material;
  }
  const Slots& s = slots_[material];
  Material& out = scratch.material;
  const Rgb kd = s.kd.texture ? lookup(s.kd, f) : Rgb(1.0f);
  out.kd = base.kd * kd;
  out.ka = base.ambient_reflectivity() * kd;
  if (s.ks.texture) out.ks = base.ks * lookup(s.ks, f);
  if (s.n.texture) out.n = base.n * lookup(s.n, f).r;
  out.emission = base.emission * (s.emission.texture ? lookup(s.emission, f) : Rgb(1.0f));
  if (modulate_emission_) out.emission *= kd;
  return out;
}

const Material& MaterialTextures::at_means(const std::vector<Material>& materials, std::uint32_t material,
                                           TexturedMaterial& scratch) const {
  const Material& base = materials[material];
  if (!textured(material)) return base;
  const Slots& s = slots_[material];
  scratch.material = base;
  scratch.index = material;
  Material& out = scratch.material;
  if (s.ks.texture) out.ks = base.ks * s.ks.mean;
  if (s.n.texture) out.n = base.n * s.n.mean.r;
  if (s.emission.texture) out.emission = base.emission * s.emission.mean;
  return out;
}

Rgb MaterialTextures::kd_factor(std::uint32_t material, const TextureFootprint& f) const {
  if (!has_kd(material)) return Rgb(1.0f);
  return lookup(slots_[material].kd, f);
}

Rgb MaterialTextures::mean_kd(const std::vector<Material>& materials, std::uint32_t material,
                              const TextureFootprint& f) const {
  return materials[material].kd * kd_factor(material, f);
}

}  // namespace illum
