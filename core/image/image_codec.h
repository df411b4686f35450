#pragma once
// The boundary between core/image and its OpenImageIO module
// (libillum_image_oiio.so, core/image/oiio/). OpenImageIO is not linked into
// the CLI or libillum.so: Debian's build pulls in about 250 libraries (GDAL,
// OpenCV, FFmpeg, OpenVDB, ...), all bound at load time, which cost 0.6 s
// before `illum --version` could print anything (issue 17). EXR and PNG are
// written directly (exr_file.h, png_file.h); the module is loaded with
// dlopen the first time something else is needed (another format, reading
// an image, comparing images).
//
// Both sides are built from this tree by the same compiler, so the interface
// is plain C++; no exception crosses it (every call returns an empty string
// on success, the reason otherwise).
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/image/image.h"

namespace illum {

// Pixels to write: `channels` interleaved values per pixel, row 0 at the top,
// float or 16-bit unsigned.
struct EncodedPixels {
  int width = 0;
  int height = 0;
  int channels = 0;
  bool floats = false;      // else std::uint16_t
  bool half_file = false;   // floats stored as half in the file
  const void* data = nullptr;
  // Metadata (name, value), written as the format allows.
  std::vector<std::pair<std::string, std::string>> attributes;
};

// What a read returns: interleaved floats as stored (no transfer function).
struct DecodedPixels {
  int width = 0;
  int height = 0;
  int channels = 0;
  int alpha_channel = -1;   // -1: the file names none
  bool float_file = false;  // half, float or double in the file
  std::string encoding;     // the illum:encoding attribute, if any
  std::string colorspace;   // oiio:ColorSpace, if any
  // The data window inside the display window (a tile of a larger image).
  int x = 0, y = 0, full_width = 0, full_height = 0;
  std::vector<std::string> channel_names;
  std::vector<std::pair<std::string, std::string>> attributes;  // string metadata
  std::vector<float> data;
};

class ImageCodec {
 public:
  virtual ~ImageCodec() = default;
  virtual bool can_write(const std::string& path) = 0;
  virtual std::string write(const std::string& path, const EncodedPixels& pixels) = 0;
  // `accept_header` sees the size and channels before the pixels are
  // allocated; returning false stops the read (the caller knows why).
  virtual std::string read(const std::string& path, DecodedPixels& out,
                           const std::function<bool(const DecodedPixels&)>& accept_header) = 0;
  // Both images RGBA floats of the same size.
  virtual std::string compare(int width, int height, const float* a, const float* b, ImageDifference& out) = 0;
};

// The module's one exported symbol; bump the suffix when ImageCodec changes.
#define ILLUM_IMAGE_CODEC_ENTRY "illum_image_codec_v1"
using ImageCodecEntry = ImageCodec* (*)();

}  // namespace illum
