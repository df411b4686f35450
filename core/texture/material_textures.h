#pragma once
// The textures of a scene's materials, as the renderers use them: opened once
// per render through the OpenImageIO module (core/image/texture_backend.h,
// loaded on first use, so a scene without textures never loads it), looked
// up with a footprint (texture_footprint.h), and applied to a material as
// tests/scenes/README.md ("Textures") says:
//   kd, ka  *= the kd texture's RGB
//   ks      *= the ks texture's RGB
//   n       *= the n texture's red channel
//   emission *= the emission texture's RGB, and, under the OpenGL model, by
//              the kd texture too (GL_MODULATE multiplies the whole primary
//              colour, emission included: OpenGL 2.1 section 3.8.13, table 3.22).
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/geometry/scene_geometry.h"
#include "core/image/texture_backend.h"
#include "core/scene/scene.h"
#include "core/texture/texture_footprint.h"

namespace illum {

// A per-thread scratch material: the last material resolved, with its
// textures applied at the last footprint.
struct TexturedMaterial {
  Material material;
  std::uint32_t index = std::numeric_limits<std::uint32_t>::max();
};

class MaterialTextures {
 public:
  // No textures: every material is returned as it is.
  MaterialTextures() = default;
  // Opens every texture of scene.materials. Throws Error(io_error,
  // "materials[i].kd_texture", ...) naming the material and the file and
  // saying why when one cannot be decoded (or the module cannot be loaded).
  explicit MaterialTextures(const Scene& scene);

  bool any() const { return any_; }
  bool textured(std::uint32_t material) const { return material < slots_.size() && slots_[material].any; }
  bool has_kd(std::uint32_t material) const { return textured(material) && slots_[material].kd.texture != nullptr; }

  // The (u, v) map of triangle t of `instance` (SceneGeometry::kNoInstance
  // for the flat arrays): its world positions and its corners' uvs
  // (SceneGeometry::triangle_positions and triangle_uvs; zero uvs when its
  // mesh has none).
  static TriangleUvMap triangle_map(const SceneGeometry& geometry, std::uint32_t instance, std::uint32_t t);

  // scene's material `material` with its textures applied at `f`: the scene's
  // material itself when it has none, else `scratch`'s.
  const Material& at(const std::vector<Material>& materials, std::uint32_t material, const TextureFootprint& f,
                     TexturedMaterial& scratch) const;

  // For lighting that is not per sample (flat and Gouraud shading, as the
  // fixed pipeline does): the material with its ks, n and emission
  // textures replaced by their means and kd left as it is (1 x the kd
  // texture is applied per sample through kd_factor).
  const Material& at_means(const std::vector<Material>& materials, std::uint32_t material,
                           TexturedMaterial& scratch) const;
  // The kd texture's value at `f` (1 without one).
  Rgb kd_factor(std::uint32_t material, const TextureFootprint& f) const;
  // The kd texture's mean over the footprint of a whole region (radiosity
  // patches): the lookup at `f` with the region's extent as its axes; the
  // material's kd itself without a kd texture.
  Rgb mean_kd(const std::vector<Material>& materials, std::uint32_t material, const TextureFootprint& f) const;

 private:
  struct Slot {
    const TextureBackend::Texture* texture = nullptr;
    TextureQuery::Wrap wrap = TextureQuery::Wrap::repeat;
    Rgb mean{1.0f};
    // TextureRef::uv_rows, applied to the footprint's point and (its 2 x 2
    // part) to its axes before the lookup; skipped when the identity.
    bool transformed = false;
    glm::vec3 uv_rows[2] = {{1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}};
  };
  struct Slots {
    Slot kd, ks, n, emission;
    bool any = false;
  };
  Rgb lookup(const Slot& slot, const TextureFootprint& f) const;

  TextureBackend* backend_ = nullptr;
  std::vector<Slots> slots_;  // per material
  bool any_ = false;
  bool modulate_emission_ = false;  // the OpenGL model
};

}  // namespace illum
