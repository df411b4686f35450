#include "core/image/png_file.h"

#include <cmath>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include <png.h>

#include "core/image/pixel_allocator.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"
#include "core/util/parallel.h"

namespace illum {
namespace {

float clamp01(float v) {
  if (!(v > 0.0f)) return 0.0f;  // also NaN
  return v < 1.0f ? v : 1.0f;
}

std::uint16_t quantize16(float v) { return static_cast<std::uint16_t>(std::lround(clamp01(v) * 65535.0f)); }

struct PngFailure {
  std::jmp_buf jump;
  char message[256] = "libpng failed";
};

void on_png_error(png_structp png, png_const_charp message) {
  auto* failure = static_cast<PngFailure*>(png_get_error_ptr(png));
  std::snprintf(failure->message, sizeof failure->message, "%s", message);
  std::longjmp(failure->jump, 1);
}

void on_png_warning(png_structp, png_const_charp) {}

// Only C objects live in this function, so libpng's longjmp on an error
// skips no destructor. Returns false with `failure.message` set.
bool encode_png(std::FILE* out, const Image& image, bool srgb, int level, std::vector<png_bytep>& rows,
                std::vector<png_text>& text, PngFailure& failure) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &failure, on_png_error, on_png_warning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(failure.jump) != 0) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, out);
  png_set_compression_level(png, level);
  // Every row filtered by Sub (each byte minus the one a pixel to its left)
  // instead of libpng's per-row trial of all five filters. Re-encoding the
  // same 1920x1080 16-bit RGBA rows at level 2 (libpng 1.6.39), CPU and
  // size, adaptive -> Sub: 1M-triangle sphere 0.148 s 1.87 MB -> 0.077 s
  // 1.80 MB; default scene 0.176 s 2.51 MB -> 0.095 s 2.29 MB; raytrace_
  // texture 0.195 s 3.09 MB -> 0.113 s 2.60 MB; raster_phong_texture 0.198 s
  // 3.16 MB -> 0.119 s 2.65 MB; raytrace_glass 0.129 s 1.26 MB -> 0.061 s
  // 1.23 MB. Up was as fast on the sphere (1.63 MB) but larger than the
  // adaptive choice on both textured scenes; zlib is one thread.
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 16,
               PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (srgb)
    png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  else
    png_set_gAMA(png, info, 1.0);
  png_set_text(png, info, text.data(), static_cast<int>(text.size()));
  png_write_info(png, info);
  png_set_swap(png);  // 16-bit samples are big-endian in the file
  png_write_image(png, rows.data());
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

std::vector<std::uint16_t> encode_samples16(const Image& image, PngEncoding encoding) {
  const bool srgb = encoding == PngEncoding::srgb;
  const std::size_t width = static_cast<std::size_t>(image.width);
  // Reserved, advised onto huge pages, then zeroed (16 MB at 1080p: 4,000
  // faults of 4 KiB otherwise, 22 % of a ray-traced illum render's).
  const std::size_t count = width * static_cast<std::size_t>(image.height) * 4;
  std::vector<std::uint16_t> samples;
  samples.reserve(count);
  advise_huge_pages(samples.data(), count * sizeof(std::uint16_t));
  samples.resize(count);
  Progress progress;
  parallel_for(static_cast<std::size_t>(image.height), 0, progress, [&](std::size_t y) {
    for (std::size_t x = 0; x < width; ++x) {
      const glm::vec4& p = image.pixels[y * width + x];
      std::uint16_t* s = &samples[(y * width + x) * 4];
      for (int c = 0; c < 3; ++c) s[c] = quantize16(srgb ? srgb_from_linear(p[c]) : p[c]);
      s[3] = quantize16(p.a);  // alpha is coverage, never gamma-encoded
    }
  });
  return samples;
}

void write_png_file(const std::filesystem::path& file, const std::string& subject, const Image& image,
                    const ImageWriteOptions& options) {
  const bool srgb = options.png_encoding == PngEncoding::srgb;
  if (options.png_zlib_level < 0 || options.png_zlib_level > 9)
    throw Error(Status::invalid_argument, subject,
                "the PNG zlib level " + std::to_string(options.png_zlib_level) + " is not in 0..9");
  const std::size_t count = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  check_memory(count, sizeof(std::uint16_t) * 4, subject, "the image's file buffer");
  std::vector<std::uint16_t> samples = encode_samples16(image, options.png_encoding);
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  for (std::size_t y = 0; y < rows.size(); ++y)
    rows[y] = reinterpret_cast<png_bytep>(&samples[y * static_cast<std::size_t>(image.width) * 4]);

  // The text chunks: our encoding record, the software, then the caller's.
  std::vector<std::pair<std::string, std::string>> attributes = {
      {"illum:encoding", srgb ? "sRGB" : "linear"}, {"Software", "Illum"}};
  attributes.insert(attributes.end(), options.attributes.begin(), options.attributes.end());
  std::vector<png_text> text(attributes.size());
  for (std::size_t i = 0; i < attributes.size(); ++i) {
    std::memset(&text[i], 0, sizeof(png_text));
    text[i].compression = PNG_TEXT_COMPRESSION_NONE;
    text[i].key = attributes[i].first.data();
    text[i].text = attributes[i].second.data();
  }

  std::FILE* out = std::fopen(file.c_str(), "wb");
  if (out == nullptr)
    throw Error(Status::io_error, subject, std::string("cannot write: ") + std::strerror(errno));
  PngFailure failure;
  const bool encoded = encode_png(out, image, srgb, options.png_zlib_level, rows, text, failure);
  const bool closed = std::fclose(out) == 0;
  if (!encoded) throw Error(Status::io_error, subject, std::string("cannot write: ") + failure.message);
  if (!closed) throw Error(Status::io_error, subject, "cannot write: the file could not be completed");
}

}  // namespace illum
