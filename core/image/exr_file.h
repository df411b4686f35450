#pragma once
// OpenEXR files written through OpenEXR itself (not OpenImageIO: see
// image_codec.h), compressed on all cores by OpenEXR's thread pool.
#include <filesystem>

#include "core/image/image.h"

namespace illum {

// Writes `image` to `file` (a temporary file; write_image renames it) as
// RGBA, 32-bit float or half, with the compression in `options`, and the
// attributes illum:encoding = oiio:ColorSpace = "linear", Software = "Illum".
// Throws Error(io_error, subject, ...) when OpenEXR fails.
void write_exr_file(const std::filesystem::path& file, const std::string& subject, const Image& image,
                    const ImageWriteOptions& options);

}  // namespace illum
