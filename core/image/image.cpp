#include "core/image/image.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <optional>
#include <system_error>

#include "core/image/exr_file.h"
#include "core/image/oiio_module.h"
#include "core/image/png_file.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"
#include "core/util/temporary_file.h"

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

// The formats written without OpenImageIO.
enum class Writer { exr, png, oiio };

Writer writer_for(const fs::path& path) {
  const std::string e = lower(path.extension().string());
  if (e == ".exr") return Writer::exr;
  if (e == ".png") return Writer::png;
  return Writer::oiio;
}

// Formats that hold linear floats; every other format gets integer values,
// encoded as the options say.
bool is_float_format(const fs::path& path) {
  const std::string e = lower(path.extension().string());
  return e == ".exr" || e == ".hdr";
}

float clamp01(float v) {
  if (!(v > 0.0f)) return 0.0f;  // also NaN
  return v < 1.0f ? v : 1.0f;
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

void check_writable_by_oiio(const fs::path& path) {
  if (path.extension().empty()) throw unknown_format(path);
  if (!oiio_codec(quoted(path), "write a " + path.extension().string() + " file").can_write(path.string()))
    throw unknown_format(path);
}

void check_image_size(const fs::path& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0)
    throw Error(Status::invalid_argument, quoted(path),
                "cannot write an empty image (" + std::to_string(image.width) + " x " +
                    std::to_string(image.height) + ")");
  const std::size_t count = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  if (image.pixels.size() != count)
    throw Error(Status::internal, quoted(path),
                "the image holds " + std::to_string(image.pixels.size()) + " pixels, not " +
                    std::to_string(image.width) + " x " + std::to_string(image.height));
}

// Any other format: floats for .hdr, 16-bit integers (encoded as asked) for
// the rest, through OpenImageIO.
void write_oiio_file(const fs::path& file, const fs::path& target, const Image& image,
                     const ImageWriteOptions& options) {
  EncodedPixels pixels;
  pixels.width = image.width;
  pixels.height = image.height;
  pixels.channels = 4;
  pixels.floats = is_float_format(target);
  const bool srgb = !pixels.floats && options.png_encoding == PngEncoding::srgb;
  const char* encoding = srgb ? "sRGB" : "linear";
  pixels.attributes = {{"oiio:ColorSpace", encoding}, {encoding_attribute, encoding}, {"Software", "Illum"}};
  pixels.attributes.insert(pixels.attributes.end(), options.attributes.begin(), options.attributes.end());
  std::vector<std::uint16_t> samples;
  if (pixels.floats) {
    pixels.data = image.pixels.data();
  } else {
    check_memory(image.pixels.size(), sizeof(std::uint16_t) * 4, quoted(target), "the image's file buffer");
    samples = encode_samples16(image, options.png_encoding);
    pixels.data = samples.data();
  }
  const std::string why = oiio_codec(quoted(target), "write it").write(file.string(), pixels);
  if (!why.empty()) throw Error(Status::io_error, quoted(target), "cannot write: " + why);
}

// Which encoding a read file holds: our own record first, then OpenImageIO's
// colour space, then the format's convention (integer files are sRGB, float
// files linear).
bool holds_srgb(const DecodedPixels& d) {
  const std::string ours = lower(d.encoding);
  const std::string colorspace = lower(d.colorspace);
  if (ours == "srgb" || ours == "linear") return ours == "srgb";
  if (colorspace == "srgb" || colorspace == "linear" || colorspace == "scene_linear") return colorspace == "srgb";
  return !d.float_file;
}

Image image_from_decoded(const DecodedPixels& d, bool srgb) {
  Image image(d.width, d.height, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
  const int channels = d.channels;
  const int alpha = d.alpha_channel >= 0 ? d.alpha_channel : (channels == 2 || channels >= 4 ? channels - 1 : -1);
  const int colour_channels = channels >= 3 ? 3 : 1;
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const float* p = &d.data[i * channels];
    glm::vec4& q = image.pixels[i];
    for (int c = 0; c < 3; ++c) {
      const float v = p[colour_channels == 3 ? c : 0];
      q[c] = srgb ? linear_from_srgb(v) : v;
    }
    if (alpha >= 0) q.a = p[alpha];
  }
  return image;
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
  if (writer_for(path) == Writer::oiio) check_writable_by_oiio(path);
}

void write_image(const fs::path& path, const Image& image, const ImageWriteOptions& options) {
  check_destination(path);
  check_image_size(path, image);
  const Writer writer = writer_for(path);
  if (writer == Writer::oiio) check_writable_by_oiio(path);
  if (!options.layers.empty() && writer != Writer::exr)
    throw Error(Status::invalid_argument, quoted(path),
                "layers (render passes) can be written only to a multi-layer .exr file, not a " +
                    path.extension().string() + " file");

  TemporaryFile temporary(path);
  switch (writer) {
    case Writer::exr: write_exr_file(temporary.path(), quoted(path), image, options); break;
    case Writer::png: write_png_file(temporary.path(), quoted(path), image, options); break;
    case Writer::oiio: write_oiio_file(temporary.path(), path, image, options); break;
  }
  temporary.commit();
}

Image read_image(const fs::path& path, const ImageReadOptions& options, ImageFileInfo* info) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(Status::io_error, quoted(path), "cannot read: no such file");
  DecodedPixels decoded;
  // An Error thrown while checking the size is kept here, not thrown through
  // the module.
  std::optional<Error> refused;
  const auto accept = [&](const DecodedPixels& header) {
    const std::uint64_t count = static_cast<std::uint64_t>(header.width) * static_cast<std::uint64_t>(header.height);
    try {
      check_memory(count, sizeof(float) * static_cast<std::uint64_t>(header.channels) + sizeof(glm::vec4),
                   quoted(path), "reading the image");
    } catch (const Error& e) {
      refused = e;
      return false;
    }
    return true;
  };
  const std::string why = oiio_codec(quoted(path), "read it").read(path.string(), decoded, accept);
  if (refused) throw *refused;
  if (!why.empty()) throw Error(Status::io_error, quoted(path), "cannot read: " + why);
  if (info != nullptr) {
    info->window = {decoded.x, decoded.y, decoded.full_width, decoded.full_height};
    info->channel_names = decoded.channel_names;
    info->attributes = decoded.attributes;
  }
  return image_from_decoded(decoded, options.decode_srgb && holds_srgb(decoded));
}

ImageDifference image_difference(const Image& a, const Image& b, const std::string& what) {
  if (a.width != b.width || a.height != b.height || a.pixels.size() != b.pixels.size())
    throw Error(Status::invalid_argument, what,
                "images differ in size: " + std::to_string(a.width) + "x" + std::to_string(a.height) + " and " +
                    std::to_string(b.width) + "x" + std::to_string(b.height));
  ImageDifference d;
  const std::string why = oiio_codec(what, "compare the images")
                              .compare(a.width, a.height, &a.pixels.data()->x, &b.pixels.data()->x, d);
  if (!why.empty()) throw Error(Status::internal, what, "cannot compare: " + why);
  if (!std::isfinite(d.psnr)) d.psnr = 999.0;
  return d;
}

}  // namespace illum
