#pragma once
// Parsing of flag values, with messages that name the flag:
//   "--samples: must be at least 1, got 0"
//   "--method: 'foo' is not one of raster, raytrace, radiosity"
#include <cstdint>
#include <string>

#include "core/scene/scene.h"
#include "core/image/image.h"

namespace illum::cli {

// A whole number in [min, max].
long long parse_integer(const std::string& text, const std::string& flag, long long min, long long max);

Method parse_method(const std::string& text, const std::string& flag);
Model parse_model(const std::string& text, const std::string& flag);
Shading parse_shading(const std::string& text, const std::string& flag);
PngEncoding parse_png_encoding(const std::string& text, const std::string& flag);
// none | rle | zips | zip | piz | dwaa | dwab
ExrCompression parse_exr_compression(const std::string& text, const std::string& flag);

}  // namespace illum::cli
