// libillum_image_oiio.so: every image format OpenImageIO knows, behind
// ImageCodec (core/image/image_codec.h). Loaded with dlopen on first use, so
// only the processes that need it pay for OpenImageIO's dependencies.
#include <cmath>
#include <memory>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "core/image/image_codec.h"

namespace illum {
namespace {

std::string pending_error(const std::string& fallback) {
  std::string why = OIIO::geterror();
  return why.empty() ? fallback : why;
}

std::string write_pixels(const std::string& path, const EncodedPixels& pixels) {
  using OIIO::TypeDesc;
  auto out = OIIO::ImageOutput::create(path);
  if (!out) return pending_error("no image format is known for this extension");
  const TypeDesc memory = pixels.floats ? TypeDesc::FLOAT : TypeDesc::UINT16;
  const TypeDesc file = pixels.floats && pixels.half_file ? TypeDesc::HALF : memory;
  // Formats without alpha (JPEG) get the colour channels only.
  const int channels = pixels.channels == 4 && !out->supports("alpha") ? 3 : pixels.channels;
  OIIO::ImageSpec spec(pixels.width, pixels.height, channels, file);
  for (const auto& [name, value] : pixels.attributes) spec.attribute(name, value);
  // Colours are not premultiplied by alpha: tell the writer not to divide.
  spec.attribute("oiio:UnassociatedAlpha", 1);
  const OIIO::stride_t x_stride = static_cast<OIIO::stride_t>(memory.size()) * pixels.channels;
  bool ok = out->open(path, spec) && out->write_image(memory, pixels.data, x_stride);
  ok = out->close() && ok;
  if (ok) return {};
  std::string why = out->geterror();
  return why.empty() ? "the encoder failed" : why;
}

std::string read_pixels(const std::string& path, DecodedPixels& out,
                        const std::function<bool(const DecodedPixels&)>& accept_header) {
  using OIIO::TypeDesc;
  OIIO::ImageSpec config;
  // The stored values as they are (no premultiplying by alpha).
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) return pending_error("not an image OpenImageIO can read");
  const OIIO::ImageSpec& spec = in->spec();
  out.width = spec.width;
  out.height = spec.height;
  out.channels = spec.nchannels;
  out.alpha_channel = spec.alpha_channel;
  const auto base = static_cast<TypeDesc::BASETYPE>(spec.format.basetype);
  out.float_file = base == TypeDesc::FLOAT || base == TypeDesc::HALF || base == TypeDesc::DOUBLE;
  out.encoding = spec.get_string_attribute("illum:encoding");
  out.colorspace = spec.get_string_attribute("oiio:ColorSpace");
  out.x = spec.x - spec.full_x;
  out.y = spec.y - spec.full_y;
  out.full_width = spec.full_width;
  out.full_height = spec.full_height;
  out.channel_names = spec.channelnames;
  for (const OIIO::ParamValue& p : spec.extra_attribs)
    if (p.type() == OIIO::TypeDesc::STRING) out.attributes.emplace_back(p.name().string(), p.get_string());
  if (out.width <= 0 || out.height <= 0 || out.channels <= 0) return "the image is empty";
  if (!accept_header(out)) return "the image was refused";
  out.data.resize(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height) *
                  static_cast<std::size_t>(out.channels));
  if (in->read_image(0, 0, 0, out.channels, TypeDesc::FLOAT, out.data.data())) return {};
  std::string why = in->geterror();
  return why.empty() ? "decoding failed" : why;
}

OIIO::ImageBuf wrap(int width, int height, const float* rgba) {
  OIIO::ImageSpec spec(width, height, 4, OIIO::TypeDesc::FLOAT);
  // ImageBuf wraps caller memory without copying; compare only reads it.
  return OIIO::ImageBuf(spec, const_cast<float*>(rgba));
}

class OiioCodec final : public ImageCodec {
 public:
  bool can_write(const std::string& path) override {
    const bool ok = OIIO::ImageOutput::create(path) != nullptr;
    if (!ok) OIIO::geterror();  // clear the pending message; the caller says more
    return ok;
  }
  std::string write(const std::string& path, const EncodedPixels& pixels) override {
    return write_pixels(path, pixels);
  }
  std::string read(const std::string& path, DecodedPixels& out,
                   const std::function<bool(const DecodedPixels&)>& accept_header) override {
    return read_pixels(path, out, accept_header);
  }
  std::string compare(int width, int height, const float* a, const float* b, ImageDifference& out) override {
    const OIIO::ImageBuf ia = wrap(width, height, a), ib = wrap(width, height, b);
    OIIO::ROI roi = OIIO::get_roi(ia.spec());
    roi.chbegin = 0;
    roi.chend = 3;
    const auto r = OIIO::ImageBufAlgo::compare(ia, ib, 5.0f / 255.0f, 1.0f / 255.0f, roi, 1);
    out.mean_error = r.meanerror;
    out.rms_error = r.rms_error;
    out.psnr = r.PSNR;
    out.max_error = r.maxerror;
    return {};
  }
};

}  // namespace
}  // namespace illum

extern "C" __attribute__((visibility("default"))) illum::ImageCodec* illum_image_codec_v1() {
  static illum::OiioCodec codec;
  return &codec;
}
