#pragma once
// A rendered image: linear RGBA floats, row 0 at the top.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "core/image/pixel_allocator.h"

namespace illum {

struct Image {
  int width = 0;
  int height = 0;
  // width * height, row-major, top row first
  std::vector<glm::vec4, PixelAllocator<glm::vec4>> pixels;

  Image() = default;
  // Checks the memory cap before allocating (Status::out_of_memory).
  Image(int width, int height, glm::vec4 fill = glm::vec4(0.0f));
  // The same without filling: for renderers that write every pixel.
  struct Uninitialized {};
  Image(int width, int height, Uninitialized);

  glm::vec4& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
  const glm::vec4& at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

// How PNG files store linear values. sRGB is the default because that is what
// image viewers expect; linear keeps the numbers as they are (for comparisons).
// Either way the file's metadata says which (oiio:ColorSpace, and a PNG text
// chunk "illum:encoding" = "sRGB" / "linear").
enum class PngEncoding { srgb, linear };

// OpenEXR's compression methods. none, rle, zips, zip and piz are lossless;
// dwaa and dwab are lossy (DCT-based, for RGB colour). piz is the default,
// by measurement on a 1080p float RGBA render (image_write_bench, all cores):
// piz 9.9 MB / 393 ms CPU, zip 10.7 MB / 411 ms, zips 12.5 MB / 361 ms,
// dwaa 0.33 MB / 152 ms but lossy. README, "Image files".
enum class ExrCompression { none, rle, zips, zip, piz, dwaa, dwab };

struct ImageWriteOptions {
  PngEncoding png_encoding = PngEncoding::srgb;
  // EXR only: store half floats instead of 32-bit floats (smaller files,
  // about 3 significant digits).
  bool exr_half = false;
  ExrCompression exr_compression = ExrCompression::piz;
  // PNG only: zlib's level, 0 (store) to 9 (smallest). 2 by measurement
  // (image_write_bench, rows Sub-filtered): 2.29 MB in 164 ms CPU against
  // libpng's default 6, 1.70 MB in 402 ms; level 1 was barely faster
  // (155 ms) and larger (2.39 MB).
  int png_zlib_level = 2;
  // EXR only: the image is the part of a larger full_width x full_height
  // image whose top-left pixel is (x, y) (a tile of a farm render): stored
  // as the file's data window inside its display window.
  struct Window {
    int x = 0, y = 0, full_width = 0, full_height = 0;
  };
  std::optional<Window> window;
  // String metadata written into the file as they are (name, value).
  std::vector<std::pair<std::string, std::string>> attributes;
  // EXR only (write_image refuses them for other formats): more layers
  // beside the image's RGBA, each channel stored as "<name>.<channel>", the
  // multi-layer convention OpenImageIO and Blender read ("diffuse.R"), as
  // 32-bit floats whatever exr_half says (depth and indices need them).
  // `values` holds width x height x channels.size() interleaved floats,
  // the image's size, and must outlive the write.
  struct Layer {
    std::string name;
    std::vector<std::string> channels;
    const float* values = nullptr;
  };
  std::vector<Layer> layers;
};

// Reading options. decode_srgb = false gives integer files' stored values
// scaled to [0,1] without the sRGB curve (what a comparison with another
// renderer's PNG wants).
struct ImageReadOptions {
  bool decode_srgb = true;
};

// What a file holds besides its pixels (read_image fills it when asked).
struct ImageFileInfo {
  // The pixels' place in the full image (a tile's data window inside its
  // display window); the whole image for ordinary files.
  ImageWriteOptions::Window window;
  std::vector<std::string> channel_names;  // as stored, e.g. R G B A
  std::vector<std::pair<std::string, std::string>> attributes;  // string metadata
};

// Statistics of a - b over the RGB channels of two images of the same size,
// as OpenImageIO's ImageBufAlgo::compare computes them: mean and RMS of the
// absolute differences, PSNR in dB (999 for identical images), the largest
// difference.
struct ImageDifference {
  double mean_error = 0.0;
  double rms_error = 0.0;
  double psnr = 0.0;
  double max_error = 0.0;
};

// The sRGB transfer function pair (IEC 61966-2-1): the exact piecewise curve
// with the linear toe below 0.0031308 (linear) / 0.04045 (encoded), not the
// 2.2 power approximation. Inputs outside [0,1] are clamped.
float srgb_from_linear(float linear);
float linear_from_srgb(float encoded);

// Throws the errors write_image would throw for `path` before anything is
// rendered: a missing folder, a folder in the way, an extension no format
// handles. (Permissions are only found out by writing.)
void check_image_path(const std::filesystem::path& path);

// Writes by extension (.exr: linear float, through OpenEXR; .png: 16-bit,
// through libpng; anything else OpenImageIO supports, through its module,
// loaded on first use: image_codec.h). Atomic: written to a temporary file
// in the same folder, then renamed, so an error never leaves a partial file. Throws Error(io_error)
// (a missing folder, an unwritable path, a failing encoder) with the path in
// the message, or Error(invalid_argument) for an empty image or an extension
// no format handles.
void write_image(const std::filesystem::path& path, const Image& image,
                 const ImageWriteOptions& options = {});

// Reads any image OpenImageIO can read (through its module) into linear RGBA
// floats; sRGB-encoded files (by their metadata, or 8/16-bit PNGs without
// it) are decoded unless options say not to. Grey images are spread to RGB;
// a missing alpha channel reads as 1.
Image read_image(const std::filesystem::path& path, const ImageReadOptions& options = {},
                 ImageFileInfo* info = nullptr);

// Compares two images of the same size (Error(invalid_argument) otherwise)
// through OpenImageIO's module; `what` names them in messages.
ImageDifference image_difference(const Image& a, const Image& b, const std::string& what);

}  // namespace illum
