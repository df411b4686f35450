#pragma once
// Render passes: the image split into the terms of the seed's illumination
// equation (issue 15, part 1), and the usual utility passes. The seed writes
// the ray-traced intensity as
//   I = I_local + rho_rg I_reflect + rho_tg I_xmit,
//   I_local = ambient + sum over lights (diffuse + specular),
// and the OpenGL model adds the material's emission. Each of those terms is
// a pass; so is the background where a primary ray or sample sees nothing,
// and, for radiosity, the direct and indirect parts of its solution. The
// summed passes of one method partition its image: per sample, before the
// display clamp, their sum is the combined colour (to float rounding: each
// term is added to its pass where the combined colour adds it).
//
// Interface-level (core/base): what a render is asked for (a PassSet in the
// RenderRequest) and what it fills (PassBuffers), shared by every method,
// the Session, the CLI and the C ABI.
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "core/image/image.h"
#include "core/image/pixel_allocator.h"
#include "core/scene/scene.h"
#include "core/util/parallel.h"

namespace illum {

// The passes, in a fixed order (the C ABI's IllumPass values are these).
// The summed ones come first.
enum class Pass : std::uint8_t {
  emission,      // OpenGL model: the material's emission e
  ambient,       // Phong: Ia kd; OpenGL: a_cm (a_cs + sum of the lights' ambient)
  diffuse,       // sum over lights of the diffuse term, shadowed
  specular,      // sum over lights of the specular term, shadowed
  reflection,    // rho_rg I_reflect (with Fresnel and total internal reflection)
  transmission,  // rho_tg tint I_xmit
  background,    // the scene's background where the eye sees nothing
  direct,        // radiosity: light from the lamps, per pixel
  indirect,      // radiosity: interreflected light from the solution
  depth,         // distance from the eye along the view axis; 1e10 on background
  normal,        // the world-space unit normal the illumination used; 0 on background
  object_index,  // index of the object in scene.objects, plus 1; 0 on background
  material_index,  // index of the material in scene.materials, plus 1; 0 on background
};
inline constexpr std::size_t kPassCount = 13;
// Passes before this one are summed into the image; the rest are not.
inline constexpr std::size_t kSummedPassCount = static_cast<std::size_t>(Pass::depth);
// The depth pass where nothing was hit (what Blender's Z pass holds there).
inline constexpr float kBackgroundDepth = 1e10f;

const char* pass_name(Pass pass);            // "diffuse", "object_index", ...
std::optional<Pass> pass_from_name(std::string_view name);
int pass_channels(Pass pass);                // 3 for colours and the normal, 1 else
const char* const* pass_channel_names(Pass pass);  // "R" "G" "B" | "X" "Y" "Z" | "Z" | "X"
inline bool is_summed(Pass pass) { return static_cast<std::size_t>(pass) < kSummedPassCount; }

// A set of passes.
class PassSet {
 public:
  PassSet() = default;
  PassSet(std::initializer_list<Pass> passes) {
    for (Pass p : passes) insert(p);
  }
  void insert(Pass p) { bits_ |= bit(p); }
  bool contains(Pass p) const { return (bits_ & bit(p)) != 0; }
  bool empty() const { return bits_ == 0; }
  bool any_summed() const { return (bits_ & ((1u << kSummedPassCount) - 1)) != 0; }
  std::vector<Pass> list() const;  // in Pass order
  std::uint32_t bits() const { return bits_; }
  static PassSet from_bits(std::uint32_t bits) {
    PassSet s;
    s.bits_ = bits & ((1u << kPassCount) - 1);
    return s;
  }
  bool operator==(const PassSet&) const = default;

 private:
  static std::uint32_t bit(Pass p) { return 1u << static_cast<unsigned>(p); }
  std::uint32_t bits_ = 0;
};

// The passes `method` produces: for raytrace its summed terms (emission
// ambient diffuse specular reflection transmission background) and the
// utility passes (depth normal object_index material_index); for radiosity
// emission direct indirect background (RadiosityRenderer::render_passes);
// for raster emission ambient diffuse specular background and the utility
// passes (core/raster/raster_passes.h; no reflection or transmission: the
// z-buffer has no such terms). A request for another pass is refused
// naming the method's passes.
PassSet method_passes(Method method);

// "all" (the method's passes) or a comma-separated list of pass names.
// Error(invalid_argument, subject) names an unknown or repeated name and
// lists the method's passes.
PassSet parse_pass_list(const std::string& text, Method method, const std::string& subject);

// Error(invalid_argument, subject) unless every pass of `passes` is one of
// method_passes(method), naming the first that is not.
void check_method_passes(PassSet passes, Method method, const std::string& subject);

// Whether a renderer keeps this view's per-sample buffers for a later
// render of the same view (core/film/kept_views.h).
enum class ViewKeeping {
  // A later material or light edit of the same view skips its primary
  // rays: what the Session's interactive callers (Blender, the C ABI) want.
  keep,
  // The caller renders once (the CLI): at 1080p the kept hits are ~40 MB of
  // fresh pages that nothing reads again, about 9 % of the CPU time of a
  // one-shot ray trace of 1M triangles (tests/bench/whole_process_bench.sh).
  discard,
};

// What a render is asked for besides its image.
struct RenderRequest {
  PassSet passes;
  ViewKeeping views = ViewKeeping::keep;
};

// One pass of a rendered image: width x height x pass_channels(pass)
// floats, pixel by pixel, row 0 at the top; linear, not clamped.
// PixelAllocator: a renderer that writes every pixel needs no zero fill
// first (PassFill::unset), which at 1080p with every pass is a serial pass
// over 220 MB.
struct PassBuffer {
  Pass pass;
  std::vector<float, PixelAllocator<float>> values;
};

// What new pass buffers hold before a render writes them.
enum class PassFill {
  background,  // what a pixel that sees nothing holds: 0, depth kBackgroundDepth
  unset,       // nothing: for a writer that sets every pixel
};

// The passes of one render, in Pass order.
struct PassBuffers {
  int width = 0;
  int height = 0;
  std::vector<PassBuffer> buffers;

  // Buffers for `passes` at width x height, filled as `fill` says; checks
  // the memory cap first (Status::out_of_memory).
  PassBuffers(PassSet passes, int width, int height, PassFill fill = PassFill::background);
  PassBuffers() = default;

  PassSet passes() const;
  PassBuffer* find(Pass pass);
  const PassBuffer* find(Pass pass) const;
  // The pixels x in [x, x + w), y in [y, y + h) of every buffer.
  PassBuffers cropped(int x, int y, int w, int h) const;
};

// The buffers as layers of a multi-layer EXR (ImageWriteOptions::layers):
// one per pass, named by pass_name, channels by pass_channel_names. They
// point into `passes`, which must outlive them.
std::vector<ImageWriteOptions::Layer> pass_layers(const PassBuffers& passes);

// What a renderer records per sample for the passes: its summed terms and
// the first hit of its primary ray.
struct SurfaceSample {
  float depth = kBackgroundDepth;  // along the view axis
  glm::vec3 normal{0.0f};
  std::uint32_t object = 0;    // index + 1, 0: nothing hit
  std::uint32_t material = 0;  // index + 1, 0: nothing hit
};
struct PassSamples {
  // kSummedPassCount terms per sample: sample i's term k at i * kSummedPassCount + k.
  std::vector<Rgb> terms;
  std::vector<SurfaceSample> surfaces;  // one per sample
  explicit PassSamples(std::size_t samples = 0)
      : terms(samples * kSummedPassCount, Rgb(0.0f)), surfaces(samples) {}
  Rgb& term(std::size_t sample, Pass pass) { return terms[sample * kSummedPassCount + static_cast<std::size_t>(pass)]; }
};

// The box filter of the passes for one tile, whose samples are ordered pixel
// by pixel, `samples` per pixel (as the tile loop's values): a summed pass
// is the mean of its samples, not clamped (so the passes of a pixel sum to
// the mean of its unclamped samples); a utility pass is the pixel's first
// sample's. Writes only the tile's pixels, so tiles may run in parallel.
void filter_pass_tile(const Tile& tile, int samples, const PassSamples& values, PassBuffers& out);

}  // namespace illum
