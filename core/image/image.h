#pragma once
// A rendered image: linear RGBA floats, row 0 at the top.
#include <cstddef>
#include <filesystem>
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

struct ImageWriteOptions {
  PngEncoding png_encoding = PngEncoding::srgb;
  // EXR only: store half floats instead of 32-bit floats (smaller files,
  // about 3 significant digits).
  bool exr_half = false;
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

// Writes by extension (.exr: linear float; .png: 16-bit; anything OpenImageIO
// supports). Atomic: written to a temporary file in the same folder, then
// renamed, so an error never leaves a partial file. Throws Error(io_error)
// (a missing folder, an unwritable path, a failing encoder) with the path in
// the message, or Error(invalid_argument) for an empty image or an extension
// no format handles.
void write_image(const std::filesystem::path& path, const Image& image,
                 const ImageWriteOptions& options = {});

// Reads any image OpenImageIO can read into linear RGBA floats; sRGB-encoded
// files (by their metadata, or 8/16-bit PNGs without it) are decoded. Grey
// images are spread to RGB; a missing alpha channel reads as 1.
Image read_image(const std::filesystem::path& path);

}  // namespace illum
