#include "core/image/image.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <system_error>


#include <OpenImageIO/imageio.h>

#include "core/util/error.h"
#include "core/util/temporary_file.h"
#include "core/util/memory_limit.h"

namespace illum {
namespace {

namespace fs = std::filesystem;

// The PNG text chunk (and generic attribute) that records how the values are
// encoded, next to OpenImageIO's own oiio:ColorSpace.
constexpr const char* encoding_attribute = "illum:encoding";

std::string quoted(const fs::path& path) { return "'" + path.string() + "'"; }

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Formats that hold linear floats; every other format gets integer values,
// encoded as the options say.
bool is_float_format(const std::string& extension) {
  const std::string e = lower(extension);
  return e == ".exr" || e == ".hdr";
}

float clamp01(float v) {
  if (!(v > 0.0f)) return 0.0f;  // also NaN
  return v < 1.0f ? v : 1.0f;
}

std::uint16_t quantize16(float v) {
  return static_cast<std::uint16_t>(std::lround(clamp01(v) * 65535.0f));
}

void check_destination(const fs::path& path) {
  if (path.empty()) throw Error(Status::invalid_argument, "image path", "is empty");
  const fs::path folder = path.parent_path();
  std::error_code ec;
  if (!folder.empty() && !fs::is_directory(folder, ec))
    throw Error(Status::io_error, quoted(path), "cannot write: the folder " + quoted(folder) + " does not exist");
  if (fs::is_directory(path, ec))
    throw Error(Status::io_error, quoted(path), "cannot write: it is a folder");
}

Error unknown_format(const fs::path& path) {
  return Error(Status::invalid_argument, quoted(path),
               "no image format is known for the extension '" + path.extension().string() + "' (use .png or .exr)");
}

}  // namespace

Image::Image(int w, int h, Uninitialized) {
  if (w < 0 || h < 0)
    throw Error(Status::invalid_argument, "image size",
                std::to_string(w) + " x " + std::to_string(h) + " is negative");
  check_memory(static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h), sizeof(glm::vec4), "image",
               "a " + std::to_string(w) + " x " + std::to_string(h) + " image");
  width = w;
  height = h;
  pixels.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
}

Image::Image(int w, int h, glm::vec4 fill) : Image(w, h, Uninitialized{}) {
  std::fill(pixels.begin(), pixels.end(), fill);
}

// IEC 61966-2-1 (sRGB), the encoding and decoding curves.
float srgb_from_linear(float linear) {
  const float v = clamp01(linear);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

float linear_from_srgb(float encoded) {
  const float v = clamp01(encoded);
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

void check_image_path(const fs::path& path) {
  check_destination(path);
  if (!OIIO::ImageOutput::create(path.string())) {
    OIIO::geterror();  // clear OpenImageIO's pending message; ours says more
    throw unknown_format(path);
  }
}

void write_image(const fs::path& path, const Image& image, const ImageWriteOptions& options) {
  using OIIO::TypeDesc;
  check_destination(path);
  if (image.width <= 0 || image.height <= 0)
    throw Error(Status::invalid_argument, quoted(path),
                "cannot write an empty image (" + std::to_string(image.width) + " x " +
                    std::to_string(image.height) + ")");
  const std::size_t count = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  if (image.pixels.size() != count)
    throw Error(Status::internal, quoted(path),
                "the image holds " + std::to_string(image.pixels.size()) + " pixels, not " +
                    std::to_string(image.width) + " x " + std::to_string(image.height));

  TemporaryFile temporary(path);
  const std::string tmp = temporary.path().string();
  auto out = OIIO::ImageOutput::create(tmp);
  if (!out) {
    OIIO::geterror();
    throw unknown_format(path);
  }

  const bool floats = is_float_format(path.extension().string());
  const bool srgb = !floats && options.png_encoding == PngEncoding::srgb;
  const int channels = out->supports("alpha") ? 4 : 3;

  TypeDesc file_format = floats ? (options.exr_half ? TypeDesc::HALF : TypeDesc::FLOAT) : TypeDesc::UINT16;
  OIIO::ImageSpec spec(image.width, image.height, channels, file_format);
  const char* encoding = srgb ? "sRGB" : "linear";
  spec.attribute("oiio:ColorSpace", encoding);
  spec.attribute(encoding_attribute, encoding);
  // Our alpha is coverage and colours are not premultiplied by it: tell the
  // writer not to divide by alpha (PNG stores straight alpha).
  spec.attribute("oiio:UnassociatedAlpha", 1);
  spec.attribute("Software", "Illum");

  bool ok = out->open(tmp, spec);
  if (ok) {
    if (floats) {
      check_memory(count, sizeof(float) * channels, quoted(path), "the image's file buffer");
      std::vector<float> data(count * channels);
      for (std::size_t i = 0; i < count; ++i)
        for (int c = 0; c < channels; ++c) data[i * channels + c] = image.pixels[i][c];
      ok = out->write_image(TypeDesc::FLOAT, data.data());
    } else {
      check_memory(count, sizeof(std::uint16_t) * channels, quoted(path), "the image's file buffer");
      std::vector<std::uint16_t> data(count * channels);
      for (std::size_t i = 0; i < count; ++i) {
        const glm::vec4& p = image.pixels[i];
        for (int c = 0; c < 3; ++c) data[i * channels + c] = quantize16(srgb ? srgb_from_linear(p[c]) : p[c]);
        // Alpha is coverage, never gamma-encoded.
        if (channels == 4) data[i * channels + 3] = quantize16(p.a);
      }
      ok = out->write_image(TypeDesc::UINT16, data.data());
    }
  }
  const bool closed = out->close();
  if (!ok || !closed) {
    std::string why = out->geterror();
    if (why.empty()) why = "the encoder failed";
    throw Error(Status::io_error, quoted(path), "cannot write: " + why);
  }
  out.reset();

  temporary.commit();
}

Image read_image(const fs::path& path) {
  using OIIO::TypeDesc;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(Status::io_error, quoted(path), "cannot read: no such file");
  OIIO::ImageSpec config;
  // Give the stored values back as they are (no premultiplying by alpha).
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path.string(), &config);
  if (!in) {
    std::string why = OIIO::geterror();
    if (why.empty()) why = "not an image OpenImageIO can read";
    throw Error(Status::io_error, quoted(path), "cannot read: " + why);
  }
  const OIIO::ImageSpec& spec = in->spec();
  const int channels = spec.nchannels;
  if (spec.width <= 0 || spec.height <= 0 || channels <= 0)
    throw Error(Status::io_error, quoted(path), "cannot read: the image is empty");
  const std::uint64_t count = static_cast<std::uint64_t>(spec.width) * static_cast<std::uint64_t>(spec.height);
  check_memory(count, sizeof(float) * static_cast<std::uint64_t>(channels) + sizeof(glm::vec4), quoted(path),
               "reading the image");

  std::vector<float> data(count * channels);
  if (!in->read_image(0, 0, 0, channels, TypeDesc::FLOAT, data.data())) {
    std::string why = in->geterror();
    throw Error(Status::io_error, quoted(path), "cannot read: " + (why.empty() ? "decoding failed" : why));
  }

  // Which encoding: our own record first, then OpenImageIO's colour space,
  // then the format's convention (integer files are sRGB, float files linear).
  const std::string ours = lower(spec.get_string_attribute(encoding_attribute));
  const std::string colorspace = lower(spec.get_string_attribute("oiio:ColorSpace"));
  const TypeDesc::BASETYPE base = static_cast<TypeDesc::BASETYPE>(spec.format.basetype);
  const bool float_file = base == TypeDesc::FLOAT || base == TypeDesc::HALF || base == TypeDesc::DOUBLE;
  bool srgb;
  if (ours == "srgb" || ours == "linear")
    srgb = ours == "srgb";
  else if (colorspace == "srgb" || colorspace == "linear" || colorspace == "scene_linear")
    srgb = colorspace == "srgb";
  else
    srgb = !float_file;

  Image image(spec.width, spec.height, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
  const int alpha = spec.alpha_channel >= 0 ? spec.alpha_channel : (channels == 2 || channels >= 4 ? channels - 1 : -1);
  const int colour_channels = channels >= 3 ? 3 : 1;
  for (std::size_t i = 0; i < count; ++i) {
    const float* p = &data[i * channels];
    glm::vec4& q = image.pixels[i];
    for (int c = 0; c < 3; ++c) {
      const float v = p[colour_channels == 3 ? c : 0];
      q[c] = srgb ? linear_from_srgb(v) : v;
    }
    if (alpha >= 0) q.a = p[alpha];
  }
  return image;
}

}  // namespace illum
