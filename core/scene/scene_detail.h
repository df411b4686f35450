#pragma once
// Private to illum_scene: the pieces the reader, the validator and the writer
// share, so that a rule (a range, the spelling of a path, the look of a number
// in a message) is written once.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "core/scene/scene.h"
#include "core/util/error.h"

namespace illum::scene_detail {

// The DOM the reader parses into. Numbers with a fraction or an exponent are
// parsed straight to float (strtof), so a float written with its shortest
// round-trip digits reads back bit for bit, with no decimal -> double ->
// float double rounding. Objects are std::maps: lookups and the duplicate-key
// check stay logarithmic even for an object with a great many x_ keys.
using Json = nlohmann::basic_json<std::map, std::vector, std::string, bool, std::int64_t, std::uint64_t, float>;

// ---- JSON paths ("objects[3].mesh.triangles[17]") ------------------------

// `parent.key`; keys that are not plain identifiers are written ["like this"].
std::string child(const std::string& parent, std::string_view key);
// `parent[index]`.
std::string element(const std::string& parent, std::size_t index);

// ---- numbers in messages ----------------------------------------------------

// Shortest text that reads back as the same float ("0.1", "1e+20", "inf").
std::string format_number(float value);
std::string format_number(double value);

// True for a float that is neither infinite nor NaN: the exponent bits are
// not all ones. Branch-free on the bit pattern so the mesh loops vectorize.
inline bool is_finite_bits(float value) {
  std::uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return (bits & 0x7f800000u) != 0x7f800000u;
}

// ---- checks shared by the reader and validate_scene -------------------------
// Each throws Error(status, path, ...) with the path of the offending value.

void check_finite(float value, const std::string& path, Status status);
// value in [lo, hi] (hi may be +inf); finite first.
void check_closed(float value, float lo, float hi, const std::string& path, Status status);
// value in (lo, hi) (hi may be +inf).
void check_open(float value, float lo, float hi, const std::string& path, Status status);
void check_int_at_least(std::int64_t value, std::int64_t lo, const std::string& path, Status status);
// value in [lo, hi]: below lo as check_int_at_least, above "is 65, at most 64".
void check_int_in(std::int64_t value, std::int64_t lo, std::int64_t hi, const std::string& path, Status status);
// Each component in [lo, hi]; paths path[0], path[1], path[2].
void check_rgb(const Rgb& value, float lo, float hi, const std::string& path, Status status);
void check_finite_vec3(const glm::vec3& value, const std::string& path, Status status);
// A 4x4 matrix of finite numbers whose last row is [0, 0, 0, 1]; element
// paths use the file's row-major order, path[row][column].
void check_affine(const glm::mat4& m, const std::string& path, Status status);

// The format version: 1 passes; a newer one is Status::unsupported with
// "format version 2 is newer than this build supports (1)".
void check_version(int version, Status status);

// validate_scene with the status its errors carry: parse_error when the
// reader checks what it read, invalid_argument for a scene built in code.
void validate_scene(const Scene& scene, Status status);

// ---- names ---------------------------------------------------------------

const char* projection_name(Camera::Projection p);
const char* falloff_name(Falloff f);
const char* light_type_name(const LightKind& kind);

}  // namespace illum::scene_detail
