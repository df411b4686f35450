#include "core/base/render_passes.h"

#include <algorithm>
#include <array>

#include "core/util/error.h"
#include "core/util/memory_limit.h"

namespace illum {
namespace {

constexpr std::array<const char*, kPassCount> kNames{
    "emission", "ambient", "diffuse", "specular", "reflection", "transmission", "background",
    "direct",   "indirect", "depth",  "normal",   "object_index", "material_index"};

constexpr const char* kColour[] = {"R", "G", "B"};
constexpr const char* kVector[] = {"X", "Y", "Z"};
constexpr const char* kDepth[] = {"Z"};
constexpr const char* kIndex[] = {"X"};

std::string pass_names_of(PassSet set) {
  std::string out;
  for (Pass p : set.list()) out += (out.empty() ? "" : ", ") + std::string(pass_name(p));
  return out;
}

}  // namespace

const char* pass_name(Pass pass) { return kNames[static_cast<std::size_t>(pass)]; }

std::optional<Pass> pass_from_name(std::string_view name) {
  for (std::size_t i = 0; i < kPassCount; ++i)
    if (name == kNames[i]) return static_cast<Pass>(i);
  return std::nullopt;
}

int pass_channels(Pass pass) { return is_summed(pass) || pass == Pass::normal ? 3 : 1; }

const char* const* pass_channel_names(Pass pass) {
  if (is_summed(pass)) return kColour;
  if (pass == Pass::normal) return kVector;
  return pass == Pass::depth ? kDepth : kIndex;
}

std::vector<Pass> PassSet::list() const {
  std::vector<Pass> out;
  for (std::size_t i = 0; i < kPassCount; ++i)
    if (contains(static_cast<Pass>(i))) out.push_back(static_cast<Pass>(i));
  return out;
}

PassSet method_passes(Method method) {
  switch (method) {
    case Method::radiosity:
      return {Pass::emission, Pass::direct, Pass::indirect, Pass::background};
    case Method::raster:
      return {Pass::emission, Pass::ambient, Pass::diffuse,       Pass::specular,      Pass::background,
              Pass::depth,    Pass::normal,  Pass::object_index,  Pass::material_index};
    case Method::raytrace:
      break;
  }
  return {Pass::emission,   Pass::ambient,    Pass::diffuse, Pass::specular,     Pass::reflection,    Pass::transmission,
          Pass::background, Pass::depth,      Pass::normal,  Pass::object_index, Pass::material_index};
}

PassSet parse_pass_list(const std::string& text, Method method, const std::string& subject) {
  const PassSet available = method_passes(method);
  if (text == "all") return available;
  PassSet set;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    const std::string name = text.substr(begin, end - begin);
    const std::optional<Pass> pass = pass_from_name(name);
    if (!pass)
      throw Error(Status::invalid_argument, subject,
                  "'" + name + "' is not a pass; the " + method_name(method) + " method's passes are: all, " +
                      pass_names_of(available));
    if (set.contains(*pass)) throw Error(Status::invalid_argument, subject, "'" + name + "' is listed twice");
    set.insert(*pass);
    begin = end + 1;
  }
  check_method_passes(set, method, subject);
  return set;
}

void check_method_passes(PassSet passes, Method method, const std::string& subject) {
  const PassSet available = method_passes(method);
  for (Pass p : passes.list()) {
    if (available.contains(p)) continue;
    throw Error(Status::invalid_argument, subject,
                std::string("'") + pass_name(p) + "' is not a pass of the " + method_name(method) +
                    " method (it has no such term); its passes are: " + pass_names_of(available));
  }
}

PassBuffers::PassBuffers(PassSet passes, int w, int h, PassFill fill) : width(w), height(h) {
  const std::uint64_t pixels = static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h);
  std::uint64_t floats = 0;
  for (Pass p : passes.list()) floats += pixels * static_cast<std::uint64_t>(pass_channels(p));
  check_memory(floats, sizeof(float), "passes", "the render passes' buffers");
  for (Pass p : passes.list()) {
    PassBuffer& b = buffers.emplace_back(PassBuffer{p, {}});
    const std::uint64_t count = pixels * static_cast<std::uint64_t>(pass_channels(p));
    if (fill == PassFill::unset)
      b.values.resize(count);
    else
      b.values.assign(count, p == Pass::depth ? kBackgroundDepth : 0.0f);
  }
}

PassSet PassBuffers::passes() const {
  PassSet set;
  for (const PassBuffer& b : buffers) set.insert(b.pass);
  return set;
}

PassBuffer* PassBuffers::find(Pass pass) {
  for (PassBuffer& b : buffers)
    if (b.pass == pass) return &b;
  return nullptr;
}

const PassBuffer* PassBuffers::find(Pass pass) const { return const_cast<PassBuffers*>(this)->find(pass); }

PassBuffers PassBuffers::cropped(int x, int y, int w, int h) const {
  PassBuffers out(passes(), w, h, PassFill::unset);
  for (std::size_t i = 0; i < buffers.size(); ++i) {
    const auto c = static_cast<std::size_t>(pass_channels(buffers[i].pass));
    for (int row = 0; row < h; ++row) {
      const std::size_t from = (static_cast<std::size_t>(y + row) * width + x) * c;
      std::copy_n(buffers[i].values.begin() + static_cast<std::ptrdiff_t>(from), static_cast<std::size_t>(w) * c,
                  out.buffers[i].values.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(row) * w * c));
    }
  }
  return out;
}

std::vector<ImageWriteOptions::Layer> pass_layers(const PassBuffers& passes) {
  std::vector<ImageWriteOptions::Layer> layers;
  for (const PassBuffer& b : passes.buffers) {
    const char* const* names = pass_channel_names(b.pass);
    layers.push_back({pass_name(b.pass), std::vector<std::string>(names, names + pass_channels(b.pass)), b.values.data()});
  }
  return layers;
}

namespace {

// The utility pass `pass` of one sample.
void write_surface(Pass pass, const SurfaceSample& s, float* out) {
  switch (pass) {
    case Pass::depth: out[0] = s.depth; return;
    case Pass::normal: out[0] = s.normal.x, out[1] = s.normal.y, out[2] = s.normal.z; return;
    case Pass::object_index: out[0] = static_cast<float>(s.object); return;
    default: out[0] = static_cast<float>(s.material); return;
  }
}

}  // namespace

void filter_pass_tile(const Tile& tile, int samples, const PassSamples& values, PassBuffers& out) {
  // The same reciprocal as the image's box filter (core/film/tile_loop.cpp).
  // Pixel by pixel: every term of the pixel's samples summed in one pass
  // over them (in sample order), then each buffer written.
  const float inv = 1.0f / static_cast<float>(samples);
  const auto per_pixel = static_cast<std::size_t>(samples);
  std::size_t first = 0;  // the pixel's first sample
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x, first += per_pixel) {
      std::array<Rgb, kSummedPassCount> sum;
      sum.fill(Rgb(0.0f));
      for (std::size_t s = first; s < first + per_pixel; ++s)
        for (std::size_t k = 0; k < kSummedPassCount; ++k) sum[k] += values.terms[s * kSummedPassCount + k];
      const std::size_t pixel = static_cast<std::size_t>(y) * static_cast<std::size_t>(out.width) + x;
      for (PassBuffer& buffer : out.buffers) {
        float* px = &buffer.values[pixel * static_cast<std::size_t>(pass_channels(buffer.pass))];
        if (!is_summed(buffer.pass)) {
          write_surface(buffer.pass, values.surfaces[first], px);
          continue;
        }
        const Rgb mean = sum[static_cast<std::size_t>(buffer.pass)] * inv;
        px[0] = mean.r, px[1] = mean.g, px[2] = mean.b;
      }
    }
}

}  // namespace illum
