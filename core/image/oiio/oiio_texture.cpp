// TextureBackend (core/image/texture_backend.h) on OpenImageIO's
// TextureSystem: MIP-mapped, anisotropically filtered lookups with the
// footprint the renderer gives.
//
// The TextureSystem filters what its files hold, so a file is first made a
// texture of linear values: decoded to float, its sRGB transfer function
// undone when the scene says "srgb" (IEC 61966-2-1, the decode OpenGL's
// GL_SRGB8 textures apply), and written by ImageBufAlgo::make_texture as a
// tiled, MIP-mapped float OpenEXR file in a private temporary folder (box
// filtered levels, as glGenerateMipmap makes them), removed when the process
// ends. Decoding and MIP-mapping happen once per file and process.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/texture.h>

#include "core/image/texture_backend.h"

namespace illum {

struct TextureBackend::Texture {
  OIIO::TextureSystem::TextureHandle* handle = nullptr;
  float mean[3] = {0.0f, 0.0f, 0.0f};
  int width = 0, height = 0;
};

namespace {

namespace fs = std::filesystem;
using OpenTexture = TextureBackend::Texture;

constexpr float kFootprintWidth = 0.7f;

// The MIP-mapped copy's tile edge. Each bilinear tap finds its tile first
// (OpenImageIO's per-thread micro-cache remembers the last one), and the taps
// of one anisotropic lookup run along the footprint's major axis across
// tiles, so larger tiles mean fewer cache look-ups and fewer taps straddling
// a tile's edge (the slow path, up to four look-ups). A 256 x 256 tile of 3
// floats is 768 KiB, and levels of at most 256 texels are one tile.
// Measured 2026-12-18, texture_bench BM_Lookup CPU per lookup at load 13,
// same run: 64 -> 2206 ns, 128 -> 2089 ns, 256 -> 1819 ns, 512 -> 1833 ns
// (half-float texels instead of float: 4293 ns, converted per tap); the
// filtered values are the same bits.
constexpr int kTileSize = 256;

// The largest footprint aspect (major / minor axis) OpenImageIO filters
// as it is; a longer footprint's minor axis is widened to major / this
// (blurrier, never aliased). The cost follows it: OpenImageIO 2.4 takes
// 2 x aspect - 1 bilinear taps along the major axis on each of two MIP
// levels (texturesys.cpp compute_ellipse_sampling), so 62 taps per lookup
// at the checker floor's far end. perf on texture_bench: 48 % of a
// textured raster render in sample_bilinear, 10 % in the ellipse set-up,
// under 2 % in the per-call overhead (per-thread info, the handle).
// Measured 2026-12-18 (load 13, 256-texel tiles, one run each):
// texture_filtering_test's mean difference from the supersampled render
// and BM_Lookup's CPU time per lookup: 16 -> 0.925/255, 1.8-2.2 us; 14 ->
// 0.968/255, 1.7 us; 12 -> 1.10/255, 1.5 us; 10 -> 1.34/255, 1.3 us; 8 ->
// 1.66/255, 1.3 us; 4 -> 2.89/255, 0.7 us. Closest texels instead of
// bilinear: 16 -> 1.16/255 at 2.1 us (the taps' cost is mostly not the
// texel reads); the trilinear and one-level MIP modes (isotropic) 2.91 and
// 3.00/255 at 0.28 and 0.17 us; other MIP-level filters than box
// (lanczos3, gaussian, blackman-harris, catmull-rom) 0.92-0.98/255 at 16
// and 1.60-1.64/255 at 8; widths 0.6 and 0.8 instead of 0.7 at 16:
// 1.35-1.37/255; conservative_filter off aliases (3.4/255 at 8). 16 is the
// least that keeps the bound of 1/255 with a margin (2026-12-17: 32,
// OpenImageIO's default, 0.882/255 at 3.1 us). The batched lookup of 16
// points would not help: OpenImageIO 2.4's batched texture() loops over
// its lanes calling this one-point lookup, saving only the per-call part.
constexpr int kMaxAnisotropy = 16;

float srgb_to_linear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

// The file's pixels as 1 (grey) or 3 (RGB) float channels, linear, with
// their mean; alpha and any further channels dropped.
std::string decode_linear(const std::string& file, bool srgb, OIIO::ImageBuf& out, float mean[3]) {
  OIIO::ImageBuf in(file);
  if (!in.read(0, 0, true, OIIO::TypeDesc::FLOAT)) {
    const std::string why = in.geterror();
    return why.empty() ? "not an image OpenImageIO can read" : why;
  }
  const int channels = in.nchannels() >= 3 ? 3 : 1;
  const OIIO::ROI roi = in.roi();
  OIIO::ImageSpec spec(roi.width(), roi.height(), channels, OIIO::TypeDesc::FLOAT);
  out.reset(spec);
  std::vector<float> pixels(static_cast<std::size_t>(roi.width()) * roi.height() * channels);
  if (!in.get_pixels(OIIO::ROI(roi.xbegin, roi.xend, roi.ybegin, roi.yend, 0, 1, 0, channels),
                     OIIO::TypeDesc::FLOAT, pixels.data()))
    return in.geterror();
  double sum[3] = {0.0, 0.0, 0.0};
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    float& v = pixels[i];
    if (!std::isfinite(v)) v = 0.0f;
    if (srgb) v = srgb_to_linear(std::clamp(v, 0.0f, 1.0f));
    sum[i % channels] += v;
  }
  const double count = static_cast<double>(pixels.size() / channels);
  for (int c = 0; c < 3; ++c) mean[c] = static_cast<float>(sum[channels == 3 ? c : 0] / count);
  out.set_pixels(OIIO::ROI(0, roi.width(), 0, roi.height(), 0, 1, 0, channels), OIIO::TypeDesc::FLOAT,
                 pixels.data());
  return {};
}

class OiioTextures final : public TextureBackend {
 public:
  OiioTextures() : system_(OIIO::TextureSystem::create(false)) {
    system_->attribute("gray_to_rgb", 1);
    system_->attribute("max_memory_MB", 1024.0f);
  }
  // The TextureSystem lives as long as the process (this object is a
  // static, destroyed at exit): it is not destroyed, because OpenImageIO
  // 2.4's TextureSystem::destroy deletes through a pointer of the wrong
  // type (ASan: new-delete-type-mismatch); the process's end frees it.
  ~OiioTextures() override {
    std::error_code ec;
    if (!folder_.empty()) fs::remove_all(folder_, ec);
  }

  const OpenTexture* open(const std::string& file, bool srgb, std::string& error) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::error_code ec;
    const auto stamp = fs::last_write_time(file, ec);
    if (ec) {
      error = "cannot read it: " + ec.message();
      return nullptr;
    }
    const auto key = std::make_tuple(file, srgb, static_cast<long long>(stamp.time_since_epoch().count()));
    if (const auto it = opened_.find(key); it != opened_.end()) return it->second;
    if (!make_folder(error)) return nullptr;

    auto t = std::make_unique<OpenTexture>();
    OIIO::ImageBuf linear;
    error = decode_linear(file, srgb, linear, t->mean);
    if (!error.empty()) return nullptr;
    t->width = linear.spec().width;
    t->height = linear.spec().height;
    const std::string tx = (folder_ / ("texture" + std::to_string(textures_.size()) + ".exr")).string();
    OIIO::ImageSpec config;
    config.tile_width = kTileSize;
    config.tile_height = kTileSize;
    config.set_format(OIIO::TypeDesc::FLOAT);
    config.attribute("maketx:filtername", "box");
    if (!OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, linear, tx, config)) {
      error = "cannot MIP-map it: " + OIIO::geterror();
      return nullptr;
    }
    t->handle = system_->get_texture_handle(OIIO::ustring(tx));
    if (t->handle == nullptr) {
      error = "the texture system cannot open its MIP-mapped copy: " + system_->geterror();
      return nullptr;
    }
    textures_.push_back(std::move(t));
    opened_.emplace(key, textures_.back().get());
    return textures_.back().get();
  }

  void lookup(const OpenTexture* texture, const TextureQuery& q, float rgb[3]) override {
    OIIO::TextureOpt opt;
    const OIIO::TextureOpt::Wrap wrap = q.wrap == TextureQuery::Wrap::clamp    ? OIIO::TextureOpt::WrapClamp
                                        : q.wrap == TextureQuery::Wrap::mirror ? OIIO::TextureOpt::WrapMirror
                                                                               : OIIO::TextureOpt::WrapPeriodic;
    opt.swrap = opt.twrap = wrap;
    // Bilinear within a level, as GL_LINEAR_MIPMAP_LINEAR; the footprint's
    // anisotropy is OpenImageIO's (its default MIP mode).
    opt.interpmode = OIIO::TextureOpt::InterpBilinear;
    // The footprint is one pixel (or sample) step, but OpenImageIO's filter
    // over it is wider than that pixel's box: each of its taps is a bilinear
    // tent between two blended MIP levels. Narrowed to 0.7, it matches a
    // box-filtered supersampled render best (texture_filtering_test, mean
    // difference 2.96/255 at width 1, 0.88 at 0.7, 2.06 at 0.5) and still
    // shows no moire at the horizon.
    opt.swidth = opt.twidth = kFootprintWidth;
    opt.anisotropic = kMaxAnisotropy;
    if (!system_->texture(texture->handle, system_->get_perthread_info(), opt,
                          q.s, q.t, q.dsdx, q.dtdx, q.dsdy, q.dtdy, 3, rgb)) {
      rgb[0] = rgb[1] = rgb[2] = 0.0f;
      system_->geterror();  // cleared: the file was readable at open
    }
  }

  void mean(const OpenTexture* texture, float rgb[3]) override { std::copy(texture->mean, texture->mean + 3, rgb); }

  void size(const OpenTexture* texture, int& width, int& height) override {
    width = texture->width;
    height = texture->height;
  }

 private:
  bool make_folder(std::string& error) {
    if (!folder_.empty()) return true;
    std::error_code ec;
    const fs::path base = fs::temp_directory_path(ec);
    std::string pattern = ((ec ? fs::path("/tmp") : base) / "illum-textures-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      error = "cannot create a temporary folder for its MIP-mapped copy in " + pattern;
      return false;
    }
    folder_ = pattern;
    return true;
  }

  OIIO::TextureSystem* system_;
  fs::path folder_;
  std::mutex mutex_;  // guards open()'s state; lookups read only their Texture
  std::vector<std::unique_ptr<OpenTexture>> textures_;
  std::map<std::tuple<std::string, bool, long long>, const OpenTexture*> opened_;
};

}  // namespace
}  // namespace illum

extern "C" __attribute__((visibility("default"))) illum::TextureBackend* illum_texture_backend_v1() {
  static illum::OiioTextures textures;
  return &textures;
}
