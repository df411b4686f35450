#include "cli_values.h"

#include <charconv>
#include <optional>
#include <string_view>
#include <utility>

#include "core/scene/scene_io.h"
#include "core/util/error.h"

namespace illum::cli {
namespace {

template <class E>
E parse_name(const std::string& text, const std::string& flag, std::optional<E> (*from_name)(std::string_view),
             const char* choices) {
  if (const std::optional<E> value = from_name(text)) return *value;
  throw Error(Status::invalid_argument, flag, "'" + text + "' is not one of " + choices);
}

std::optional<PngEncoding> png_encoding_from_name(std::string_view name) {
  if (name == "srgb") return PngEncoding::srgb;
  if (name == "linear") return PngEncoding::linear;
  return std::nullopt;
}

std::optional<ExrCompression> exr_compression_from_name(std::string_view name) {
  static constexpr std::pair<std::string_view, ExrCompression> names[] = {
      {"none", ExrCompression::none}, {"rle", ExrCompression::rle},   {"zips", ExrCompression::zips},
      {"zip", ExrCompression::zip},   {"piz", ExrCompression::piz},   {"dwaa", ExrCompression::dwaa},
      {"dwab", ExrCompression::dwab}};
  for (const auto& [n, value] : names)
    if (n == name) return value;
  return std::nullopt;
}

}  // namespace

long long parse_integer(const std::string& text, const std::string& flag, long long min, long long max) {
  long long value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec == std::errc::invalid_argument || ptr != end)
    throw Error(Status::invalid_argument, flag, "'" + text + "' is not a whole number");
  if (ec == std::errc::result_out_of_range || value < min || value > max)
    throw Error(Status::invalid_argument, flag,
                "must be between " + std::to_string(min) + " and " + std::to_string(max) + ", got " + text);
  return value;
}

Method parse_method(const std::string& text, const std::string& flag) {
  return parse_name<Method>(text, flag, method_from_name, "raster, raytrace, radiosity");
}
Model parse_model(const std::string& text, const std::string& flag) {
  return parse_name<Model>(text, flag, model_from_name, "phong, opengl");
}
Shading parse_shading(const std::string& text, const std::string& flag) {
  return parse_name<Shading>(text, flag, shading_from_name, "flat, gouraud, phong");
}
PngEncoding parse_png_encoding(const std::string& text, const std::string& flag) {
  return parse_name<PngEncoding>(text, flag, png_encoding_from_name, "srgb, linear");
}
ExrCompression parse_exr_compression(const std::string& text, const std::string& flag) {
  return parse_name<ExrCompression>(text, flag, exr_compression_from_name, "none, rle, zips, zip, piz, dwaa, dwab");
}

}  // namespace illum::cli
