#include "povray_compare/pov_text.h"

#include <charconv>
#include <cmath>

#include "core/util/error.h"

namespace illum::pov {
namespace {

bool is_identifier_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

template <class T>
std::string shortest(T value) {
  if (!std::isfinite(value))
    throw Error(Status::internal, "povray export", "a non-finite number reached the SDL writer");
  if (value == T(0)) return "0";  // also turns -0 into 0
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, result.ptr);
}

}  // namespace

std::string identifier(std::string_view prefix, std::string_view name, std::size_t index) {
  std::string out(prefix);
  out += '_';
  std::size_t kept = 0;
  for (char c : name) {
    if (kept == 24) break;
    out += is_identifier_char(c) ? c : '_';
    ++kept;
  }
  out += '_';
  out += std::to_string(index);
  return out;
}

std::string comment_text(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (out.size() == 60) break;
    const bool plain = is_identifier_char(c) || c == ' ' || c == '-' || c == '.' || c == ',' || c == ':' ||
                       c == '(' || c == ')';
    out += plain ? c : '_';
  }
  return out;
}

std::string number(double value) { return shortest(value); }
std::string number(float value) { return shortest(value); }

std::string vec3(const glm::vec3& v) {
  return "<" + number(v.x) + ", " + number(v.y) + ", " + number(v.z) + ">";
}
std::string vec3(const glm::dvec3& v) {
  return "<" + number(v.x) + ", " + number(v.y) + ", " + number(v.z) + ">";
}

}  // namespace illum::pov
