#pragma once
// Text that goes into POV-Ray's scene language (SDL) and ini files. Nothing a
// scene file says (object and material names) reaches SDL except through
// these functions, so a hostile name can neither break the parse nor inject
// directives.
#include <cstddef>
#include <string>
#include <string_view>

#include <glm/glm.hpp>

namespace illum::pov {

// An SDL identifier for item `index` of a kind: `prefix` (an upper-case
// letter or two, e.g. "T" for textures) + "_" + the name reduced to
// [A-Za-z0-9_] (at most 24 characters of it) + "_" + index. The upper-case
// prefix keeps it clear of POV-Ray's keywords, which are all lower case, and
// the index keeps names that sanitize alike apart.
std::string identifier(std::string_view prefix, std::string_view name, std::size_t index);

// `text` reduced to what may stand in a `//` comment and be read back by a
// person: letters, digits, spaces and _ - . , : ( ), at most 60 characters;
// anything else becomes '_', so it holds no line break, directive (#),
// comment delimiter or brace.
std::string comment_text(std::string_view text);

// A finite number as SDL reads it: the shortest decimal that reads back as
// the same float ("0.8", "1e-06"). Throws Error(internal) for NaN/infinity,
// which no validated scene produces.
std::string number(double value);
std::string number(float value);
// "<x, y, z>"
std::string vec3(const glm::vec3& v);
std::string vec3(const glm::dvec3& v);

}  // namespace illum::pov
