#pragma once
// What a Phong-shaded re-shade needs per sample once the geometry is known:
// the material and, per light, the model's LightFactors (plus the OpenGL
// lights' ambient sum when any light has one). Built from the visibility
// buffer on the first re-shade after a rasterization, it turns the next kd /
// ks / n edits into a few multiplies and one pow per light and sample: no
// interpolation, normalization or light direction is computed again.
//
// Stored in the visibility buffer's order (tile blocks), so sample i here is
// sample i there. It is valid for one visibility buffer (its generation) and
// one set of prepared lights and model settings; RasterRenderer checks both.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/raster/scratch_array.h"
#include "core/scene/scene.h"
#include "core/shading/illumination.h"

namespace illum {

// The per-sample layout is `floats_per_sample` floats: the ambient sum (3,
// only when has_ambient) then 3 per light (LightFactors' members in order).
class LightFactorBuffer {
 public:
  // What the factors were computed for: any difference means build again.
  struct Key {
    std::uint64_t visibility_generation = 0;
    std::vector<PreparedLight> lights;
    Model model = Model::phong;
    bool local_viewer = false;
    bool reverses_back_faces = false;
    bool operator==(const Key&) const = default;
  };

  // Bytes a buffer for `samples` samples and this light set would take.
  static std::uint64_t bytes_for(std::size_t samples, std::size_t lights, bool has_ambient) {
    return static_cast<std::uint64_t>(samples) * (sizeof(std::uint32_t) + sizeof(float) * floats_for(lights, has_ambient));
  }

  // Sizes for `samples` samples (contents indeterminate until written) and
  // marks the buffer as not yet valid for any key.
  void reset(std::size_t samples, std::size_t lights, bool has_ambient) {
    valid_ = false;
    has_ambient_ = has_ambient;
    floats_per_sample_ = floats_for(lights, has_ambient);
    materials_.resize(samples);
    factors_.resize(samples * floats_per_sample_);
  }
  void release() {
    valid_ = false;
    materials_ = {};
    factors_ = {};
  }

  bool valid_for(const Key& key) const { return valid_ && key_ == key; }
  void set_valid(Key key) {
    key_ = std::move(key);
    valid_ = true;
  }

  bool has_ambient() const { return has_ambient_; }
  std::size_t floats_per_sample() const { return floats_per_sample_; }
  // Material of sample i, or no_material where no triangle covers it.
  std::uint32_t* materials() { return materials_.data(); }
  const std::uint32_t* materials() const { return materials_.data(); }
  float* factors(std::size_t i) { return factors_.data() + i * floats_per_sample_; }
  const float* factors(std::size_t i) const { return factors_.data() + i * floats_per_sample_; }

  static constexpr std::uint32_t no_material = 0xffffffffu;

 private:
  static std::size_t floats_for(std::size_t lights, bool has_ambient) { return 3 * lights + (has_ambient ? 3 : 0); }

  ScratchArray<std::uint32_t> materials_;
  ScratchArray<float> factors_;
  std::size_t floats_per_sample_ = 0;
  bool has_ambient_ = false;
  bool valid_ = false;
  Key key_;
};

}  // namespace illum
