// The checks, paths and number formatting shared by the scene reader, the
// validator and the writer (scene_detail.h), and rigid_camera_matrix.
#include <charconv>
#include <cmath>
#include <limits>

#include "core/scene/look_at.h"
#include "core/scene/scene_detail.h"
#include "core/scene/scene_io.h"

namespace illum {
namespace scene_detail {
namespace {

bool is_identifier(std::string_view key) {
  if (key.empty()) return false;
  for (char c : key) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return false;
  }
  return true;
}

std::string interval(float lo, float hi, bool closed) {
  const std::string right = std::isinf(hi) ? "inf)" : format_number(hi) + (closed ? "]" : ")");
  return std::string(closed ? "[" : "(") + format_number(lo) + ", " + right;
}

}  // namespace

std::string child(const std::string& parent, std::string_view key) {
  if (is_identifier(key)) return parent.empty() ? std::string(key) : parent + "." + std::string(key);
  return parent + "[" + Json(std::string(key)).dump(-1, ' ', false, Json::error_handler_t::replace) + "]";
}

std::string element(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

namespace {

// Shortest round-trip digits of a float or a double (std::to_chars).
template <class Number>
std::string shortest_text(Number value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, result.ptr);
}

}  // namespace

std::string format_number(float value) { return shortest_text(value); }
std::string format_number(double value) { return shortest_text(value); }

void check_finite(float value, const std::string& path, Status status) {
  if (!std::isfinite(value)) throw Error(status, path, "not a finite number (" + format_number(value) + ")");
}

void check_closed(float value, float lo, float hi, const std::string& path, Status status) {
  check_finite(value, path, status);
  if (!(value >= lo && value <= hi))
    throw Error(status, path, format_number(value) + " is outside " + interval(lo, hi, true));
}

void check_open(float value, float lo, float hi, const std::string& path, Status status) {
  check_finite(value, path, status);
  if (!(value > lo && value < hi))
    throw Error(status, path, format_number(value) + " is outside " + interval(lo, hi, false));
}

void check_int_at_least(std::int64_t value, std::int64_t lo, const std::string& path, Status status) {
  if (value < lo) throw Error(status, path, std::to_string(value) + " is below the minimum " + std::to_string(lo));
}

void check_int_in(std::int64_t value, std::int64_t lo, std::int64_t hi, const std::string& path, Status status) {
  check_int_at_least(value, lo, path, status);
  if (value > hi) throw Error(status, path, "is " + std::to_string(value) + ", at most " + std::to_string(hi));
}

void check_rgb(const Rgb& value, float lo, float hi, const std::string& path, Status status) {
  for (int c = 0; c < 3; ++c) check_closed(value[c], lo, hi, element(path, c), status);
}

void check_finite_vec3(const glm::vec3& value, const std::string& path, Status status) {
  for (int c = 0; c < 3; ++c) check_finite(value[c], element(path, c), status);
}

void check_affine(const glm::mat4& m, const std::string& path, Status status) {
  // glm is column-major: row r, column c of the written matrix is m[c][r].
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) check_finite(m[c][r], element(element(path, r), c), status);
  if (m[0][3] != 0.0f || m[1][3] != 0.0f || m[2][3] != 0.0f || m[3][3] != 1.0f)
    throw Error(status, element(path, 3),
                "the last row must be [0, 0, 0, 1] (a projective matrix does not place an object or camera)");
}

}  // namespace scene_detail

glm::mat4 rigid_camera_matrix(const glm::mat4& world_from_camera, Status status) {
  const std::string path = "camera.matrix";
  scene_detail::check_affine(world_from_camera, path, status);
  const glm::vec3 x(world_from_camera[0]), y(world_from_camera[1]), z(world_from_camera[2]);
  const float lx = glm::length(x), ly = glm::length(y), lz = glm::length(z);
  const float det = glm::dot(x, glm::cross(y, z));
  if (!(lx > 0.0f && ly > 0.0f && lz > 0.0f) || !(std::fabs(det) > 1e-6f * lx * ly * lz))
    throw Error(status, path, "is singular (its rotation part has no inverse), so it does not place a camera");

  const float tolerance = 1e-6f;
  const bool orthonormal = std::fabs(glm::dot(x, x) - 1.0f) <= tolerance &&
                           std::fabs(glm::dot(y, y) - 1.0f) <= tolerance &&
                           std::fabs(glm::dot(z, z) - 1.0f) <= tolerance &&
                           std::fabs(glm::dot(x, y)) <= tolerance && std::fabs(glm::dot(x, z)) <= tolerance &&
                           std::fabs(glm::dot(y, z)) <= tolerance && det > 0.0f;
  if (orthonormal) return world_from_camera;

  // Gram-Schmidt from the view axis: where the camera looks matters most,
  // then which way is up; +X follows from them (right-handed, x = y cross z).
  const glm::vec3 back = z / lz;
  const glm::vec3 up_raw = y - glm::dot(y, back) * back;
  const glm::vec3 up = glm::normalize(up_raw);
  // The last row is [0, 0, 0, 1] (check_affine), so the translation column
  // keeps its w = 1.
  return camera_frame(glm::cross(up, back), up, back, glm::vec3(world_from_camera[3]));
}

}  // namespace illum
