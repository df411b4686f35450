#pragma once
// 16-bit PNG files written through libpng itself (not OpenImageIO: see
// image_codec.h).
#include <filesystem>
#include <cstdint>
#include <string>
#include <vector>

#include "core/image/image.h"

namespace illum {

// Writes `image` to `file` (a temporary file; write_image renames it) as
// 16-bit RGBA, values sRGB-encoded or linear as `options` says, recorded in
// an sRGB chunk (or gAMA 1.0 for linear) and in the text chunks
// illum:encoding ("sRGB" / "linear") and Software = "Illum". Alpha is
// coverage, never encoded. Throws Error(io_error, subject, ...) when libpng
// or the file fails.
void write_png_file(const std::filesystem::path& file, const std::string& subject, const Image& image,
                    const ImageWriteOptions& options);

// The 16-bit samples of `image`, RGBA interleaved, host byte order: colour
// sRGB-encoded (or as it is, for linear), alpha as it is; values clamped to
// [0,1], NaN as 0. Rows encoded in parallel (the sRGB curve is the cost).
std::vector<std::uint16_t> encode_samples16(const Image& image, PngEncoding encoding);

}  // namespace illum
