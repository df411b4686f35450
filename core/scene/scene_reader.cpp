// Reading a scene file (format version 1, tests/scenes/README.md): the JSON
// is parsed with nlohmann-json, its structure (keys, types, references,
// buffers) is checked here, and every value rule is left to validate_scene so
// that files and scenes built in code obey the same code.
#include <sys/mman.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>

#include "core/scene/look_at.h"
#include "core/scene/scene_detail.h"
#include "core/scene/scene_io.h"
#include "core/util/memory_limit.h"

namespace illum {
namespace {

namespace fs = std::filesystem;
using namespace scene_detail;

constexpr Status bad = Status::parse_error;

static_assert(sizeof(glm::vec3) == 3 * sizeof(float) && sizeof(glm::uvec3) == 3 * sizeof(std::uint32_t),
              "mesh arrays are read straight into glm vectors");

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw Error(bad, path, what); }

std::string type_phrase(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::boolean: return j.get<bool>() ? "true" : "false";
    case Json::value_t::string: return "a string";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned: return "the number " + j.dump();
    case Json::value_t::number_float: return "the number " + format_number(j.get<float>());
    case Json::value_t::array: return "an array of " + std::to_string(j.size()) + " values";
    case Json::value_t::object: return "an object";
    case Json::value_t::binary: return "a long array of numbers";  // see NumberArrays
    default: return "something else";
  }
}

bool is_extension_key(const std::string& key) { return key.size() >= 2 && key[0] == 'x' && key[1] == '_'; }

void check_keys(const Json& object, const std::string& path, std::initializer_list<const char*> allowed) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    const std::string& key = it.key();
    if (is_extension_key(key)) continue;
    if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail(child(path, key), "unknown key (known here: " + list + "; keys starting with x_ are free for extensions)");
    }
  }
}

const Json& expect_object(const Json& j, const std::string& path) {
  if (!j.is_object()) fail(path, "expected an object, got " + type_phrase(j));
  return j;
}

const Json* find(const Json& object, const char* key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

const Json& require(const Json& object, const std::string& path, const char* key) {
  const Json* value = find(object, key);
  if (!value) fail(child(path, key), "required but missing");
  return *value;
}

float number(const Json& j, const std::string& path) {
  float value;
  if (const float* f = j.get_ptr<const float*>()) value = *f;
  else if (const std::uint64_t* u = j.get_ptr<const std::uint64_t*>()) value = static_cast<float>(*u);
  else if (const std::int64_t* i = j.get_ptr<const std::int64_t*>()) value = static_cast<float>(*i);
  else fail(path, "expected a number, got " + type_phrase(j));
  check_finite(value, path, bad);
  return value;
}

// JSON has one kind of number, so 4.0 counts as the integer 4; 4.5 does not.
std::int64_t integer(const Json& j, const std::string& path) {
  if (const std::uint64_t* u = j.get_ptr<const std::uint64_t*>()) {
    if (*u > static_cast<std::uint64_t>(INT64_MAX)) fail(path, j.dump() + " is too large");
    return static_cast<std::int64_t>(*u);
  }
  if (const std::int64_t* i = j.get_ptr<const std::int64_t*>()) return *i;
  if (const float* f = j.get_ptr<const float*>()) {
    if (std::isfinite(*f) && *f == std::floor(*f) && std::fabs(*f) < 9e18f) return static_cast<std::int64_t>(*f);
    fail(path, "expected an integer, got " + format_number(*f));
  }
  fail(path, "expected an integer, got " + type_phrase(j));
}

int int_field(const Json& j, const std::string& path) {
  const std::int64_t value = integer(j, path);
  if (value > INT_MAX) fail(path, std::to_string(value) + " is too large (the largest allowed is " + std::to_string(INT_MAX) + ")");
  if (value < INT_MIN) fail(path, std::to_string(value) + " is too small");
  return static_cast<int>(value);
}

bool boolean(const Json& j, const std::string& path) {
  if (!j.is_boolean()) fail(path, "expected true or false, got " + type_phrase(j));
  return j.get<bool>();
}

const std::string& string(const Json& j, const std::string& path) {
  if (!j.is_string()) fail(path, "expected a string, got " + type_phrase(j));
  return j.get_ref<const std::string&>();
}

glm::vec3 triple(const Json& j, const std::string& path, const char* what) {
  if (!j.is_array() || j.size() != 3) fail(path, std::string("expected ") + what + ", got " + type_phrase(j));
  return {number(j[0], element(path, 0)), number(j[1], element(path, 1)), number(j[2], element(path, 2))};
}

Rgb rgb(const Json& j, const std::string& path) { return triple(j, path, "an RGB triple [r, g, b]"); }
glm::vec3 vec3(const Json& j, const std::string& path) { return triple(j, path, "a vector [x, y, z]"); }

// Four rows of four numbers acting on column vectors; glm is column-major, so
// row r, column c goes to m[c][r].
glm::mat4 matrix(const Json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 4)
    fail(path, "expected a 4x4 matrix (four rows of four numbers), got " + type_phrase(j));
  glm::mat4 m(1.0f);
  for (int r = 0; r < 4; ++r) {
    const Json& row = j[r];
    const std::string row_path = element(path, r);
    if (!row.is_array() || row.size() != 4) fail(row_path, "expected a row of four numbers, got " + type_phrase(row));
    for (int c = 0; c < 4; ++c) m[c][r] = number(row[c], element(row_path, c));
  }
  return m;
}

// Two rows of three numbers, [[a, b, c], [d, e, f]]: a texture's (u, v)
// transform (TextureRef::uv_rows); its singularity is scene validation's.
void read_uv_transform(const Json& j, const std::string& path, TextureRef& t) {
  if (!j.is_array() || j.size() != 2)
    fail(path, "expected a 2x3 matrix [[a, b, c], [d, e, f]] (two rows of three numbers), got " + type_phrase(j));
  for (int r = 0; r < 2; ++r)
    t.uv_rows[r] = triple(j[r], element(path, r), "a row of three numbers [a, b, c]");
}

// A string that must be one of `names`; returns its position in the list.
std::size_t choice(const Json& j, const std::string& path, std::initializer_list<const char*> names) {
  const std::string& text = string(j, path);
  std::size_t index = 0;
  std::string list;
  for (const char* name : names) {
    if (text == name) return index;
    list += (list.empty() ? "\"" : ", \"") + std::string(name) + "\"";
    ++index;
  }
  fail(path, "\"" + text + "\" is not one of " + list);
}

// nlohmann reports the byte position of the last character it read (1 for
// the first); messages give a line and column instead.
std::string line_column(std::string_view text, std::size_t byte) {
  const std::size_t pos = std::min(byte == 0 ? 0 : byte - 1, text.size());
  std::size_t line = 1, line_start = 0;
  for (std::size_t i = 0; i < pos; ++i)
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  return std::to_string(line) + ":" + std::to_string(pos - line_start + 1);
}

// Long arrays of plain numbers (mesh arrays, in practice) are kept out of the
// DOM: a JSON value per number costs 16 bytes, an allocation-heavy vector
// growth and a destructor call each. They are collected as doubles (exact for
// every float and every integer a mesh can use) and the DOM holds a binary
// value whose subtype is the array's index here. The reader knows the trick;
// since JSON text has no binary values, nothing else can look like it.
using NumberArrays = std::vector<std::vector<double>>;
constexpr std::size_t compact_array_min = 16;

// Builds the DOM from nlohmann's SAX events, knowing at every moment the JSON
// path of the value being read. That path is what a number too large for a
// float (1e999: nlohmann refuses it rather than making it infinity) and a
// duplicate key are reported with; syntax errors get a line and column.
class DomBuilder {
 public:
  DomBuilder(Json& root, NumberArrays& numbers, std::string_view text, const std::string& source_name)
      : root_(root), numbers_(numbers), text_(text), source_name_(source_name) {}

  bool null() { return add(Json(nullptr)); }
  bool boolean(bool value) { return add(Json(value)); }
  bool number_integer(std::int64_t value) { return number(static_cast<double>(value), Json(value)); }
  bool number_unsigned(std::uint64_t value) { return number(static_cast<double>(value), Json(value)); }
  bool number_float(float value, const std::string&) { return number(value, Json(value)); }
  bool string(std::string& value) { return add(Json(std::move(value))); }
  bool binary(Json::binary_t& value) { return add(Json(std::move(value))); }
  bool start_object(std::size_t) {
    Json* object = place(Json(Json::value_t::object));
    stack_.push_back({object, {}, {}, false});
    return true;
  }
  bool key(std::string& key) {
    Frame& frame = stack_.back();
    if (frame.value->contains(key))
      fail(child(path_of_frame(stack_.size() - 1), key), "appears twice in the same object");
    frame.key = std::move(key);
    return true;
  }
  bool end_object() {
    stack_.pop_back();
    return true;
  }
  bool start_array(std::size_t) {
    Json* array = place(Json(Json::value_t::array));
    stack_.push_back({array, {}, {}, true});
    return true;
  }
  bool end_array() {
    Frame& frame = stack_.back();
    if (frame.numbers_only && frame.pending.size() >= compact_array_min) {
      *frame.value = Json::binary({}, numbers_.size());
      numbers_.push_back(std::move(frame.pending));
    } else {
      flush(frame);
    }
    stack_.pop_back();
    return true;
  }
  bool parse_error(std::size_t position, const std::string& last_token, const nlohmann::detail::exception& e) {
    // 406: a number that does not fit the float type.
    if (e.id == 406) fail(path_of_next_value(), "not a finite number (" + last_token + " is too large for a float)");
    std::string detail = e.what();
    // "[json.exception.parse_error.101] parse error at line 1, column 5: syntax error ..." -> "syntax error ..."
    if (const std::size_t at = detail.find("parse error"); at != std::string::npos)
      if (const std::size_t colon = detail.find(": ", at); colon != std::string::npos) detail = detail.substr(colon + 2);
    throw Error(bad, source_name_ + ":" + line_column(text_, position), "malformed JSON: " + detail);
  }

 private:
  struct Frame {
    Json* value;                  // an open object or array
    std::string key;              // objects: the key of the value being read
    std::vector<double> pending;  // arrays: the numbers so far, while numbers_only
    bool numbers_only;            // arrays: nothing but numbers so far
  };

  bool number(double value, Json&& json) {
    if (!stack_.empty() && stack_.back().numbers_only) {
      stack_.back().pending.push_back(value);
      return true;
    }
    return add(std::move(json));
  }

  // Turns an array's pending numbers into ordinary elements (integral values
  // become integers, which every rule treats as the same number).
  static void flush(Frame& frame) {
    if (!frame.numbers_only) return;
    frame.numbers_only = false;
    auto& array = frame.value->get_ref<Json::array_t&>();
    array.reserve(frame.pending.size());
    for (double d : frame.pending) {
      // As nlohmann's own lexer types them: unsigned when not negative.
      if (d == std::floor(d) && !std::signbit(d) && d < 1.8e19) array.emplace_back(static_cast<std::uint64_t>(d));
      else if (d == std::floor(d) && d < 0.0 && d > -9e18) array.emplace_back(static_cast<std::int64_t>(d));
      else array.emplace_back(static_cast<float>(d));
    }
    frame.pending = {};
  }

  bool add(Json&& value) {
    place(std::move(value));
    return true;
  }

  Json* place(Json&& value) {
    if (stack_.empty()) {
      root_ = std::move(value);
      return &root_;
    }
    Frame& frame = stack_.back();
    if (frame.value->is_array()) {
      flush(frame);
      auto& array = frame.value->get_ref<Json::array_t&>();
      array.push_back(std::move(value));
      return &array.back();
    }
    auto& object = frame.value->get_ref<Json::object_t&>();
    // The key is copied, not moved: it names the open child in error paths.
    return &object.emplace(frame.key, std::move(value)).first->second;
  }

  static std::size_t element_count(const Frame& f) { return f.value->size() + f.pending.size(); }

  // The path of the container that stack_[depth] holds open: frame i holds
  // the value open in frame i + 1 as its last element (arrays) or under its
  // current key (objects).
  std::string path_of_frame(std::size_t depth) const {
    std::string path;
    for (std::size_t i = 0; i < depth; ++i) {
      const Frame& f = stack_[i];
      path = f.value->is_array() ? element(path, element_count(f) - 1) : child(path, f.key);
    }
    return path;
  }

  std::string path_of_next_value() const {
    if (stack_.empty()) return source_name_;
    const Frame& top = stack_.back();
    const std::string path = path_of_frame(stack_.size() - 1);
    return top.value->is_array() ? element(path, element_count(top)) : child(path, top.key);
  }

  Json& root_;
  NumberArrays& numbers_;
  std::string_view text_;
  const std::string& source_name_;
  std::vector<Frame> stack_;
};

template <class T>
T byteswap_value(T value) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  std::reverse(bytes, bytes + sizeof(T));
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

// Sizes `v` to `n` elements. For a large array, page faults, not copying,
// dominate reading a big buffer, so its pages are first advised onto
// transparent huge pages (a 2 MiB page faults in once instead of 512 times)
// and then populated in one call rather than one fault at a time. Both are
// hints: where the kernel declines, the array is faulted in as usual.
template <class V>
void resize_for_bulk(std::vector<V>& v, std::size_t n) {
  v.clear();
  v.reserve(n);
  const std::size_t bytes = n * sizeof(V);
  if (bytes >= (std::size_t{1} << 20)) {
    const std::uintptr_t page = 4096;
    const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(v.data()) + page - 1) & ~(page - 1);
    const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(v.data()) + bytes) & ~(page - 1);
    if (end > begin) {
      void* const start = reinterpret_cast<void*>(begin);
      ::madvise(start, end - begin, MADV_HUGEPAGE);
#ifdef MADV_POPULATE_WRITE
      ::madvise(start, end - begin, MADV_POPULATE_WRITE);
#endif
    }
  }
  v.resize(n);
}

// A file's uri (a buffer's, a texture's image): a non-empty path relative
// to the scene file's folder, as a path. `file` and `kind` name it in the
// messages: "give the <file> file's path", "<kind> uris are relative".
fs::path relative_uri(const std::string& uri, const std::string& path, const char* file, const char* kind) {
  if (uri.empty()) fail(path, std::string("is empty (give the ") + file + " file's path relative to the scene file)");
  // The operating system stops a file name at a NUL ("b.bin\u0000../x" would
  // open b.bin while the folder check saw the whole string).
  if (uri.find('\0') != std::string::npos) fail(path, "contains a NUL character (\\u0000)");
  fs::path relative(uri);
  if (relative.is_absolute() || relative.has_root_path())
    fail(path, "\"" + uri + "\" is an absolute path (" + kind + " uris are relative to the scene file's folder)");
  return relative;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// The parts of a scene file that need state: buffer files (opened once each)
// and the running total of geometry bytes checked against the memory cap.
class SceneReader {
 public:
  SceneReader(const fs::path& base_dir, const NumberArrays& numbers)
      : base_dir_(base_dir.empty() ? fs::path(".") : base_dir), numbers_(numbers) {}

  Scene read(const Json& root, const std::string& source_name);

 private:
  Camera read_camera(const Json& j);
  Material read_material(const Json& j, const std::string& path);
  TextureRef read_texture(const Json& j, const std::string& path);
  Light read_light(const Json& j, const std::string& path);
  Object read_object(const Json& j, const std::string& path);
  void read_mesh(const Json& j, const std::string& mesh_path, Mesh& out, bool named = false);
  void read_meshes(const Json& j, Scene& scene);
  RenderSettings read_render(const Json& j);
  RadiositySettings read_radiosity(const Json& j);

  // A mesh array: inline flat values or a buffer, into `out` (whose element
  // is a group of `group` values of type T).
  template <class T, class V>
  void read_array(const Json& j, const std::string& path, std::vector<V>& out, const char* group_meaning);
  // Checks that `count` values make whole groups, charges them against the
  // memory cap and sizes `out` for them; returns where the values go.
  template <class T, class V>
  T* sized_for(std::size_t count, const std::string& path, std::vector<V>& out, const char* group_meaning);
  template <class T>
  T inline_value(const Json& j, const std::string& path, std::size_t i);
  template <class T, class V>
  void read_compact(const std::vector<double>& numbers, const std::string& path, std::vector<V>& out,
                    const char* group_meaning);
  template <class T, class V>
  void read_buffer(const Json& j, const std::string& path, std::vector<V>& out, const char* group_meaning);
  fs::path resolve_uri(const std::string& uri, const std::string& path);
  std::FILE* open_buffer_file(const fs::path& file, const std::string& uri, const std::string& path);
  void reserve_geometry(std::uint64_t count, std::uint64_t size, const std::string& path);

  fs::path base_dir_;
  const NumberArrays& numbers_;
  fs::path canonical_base_;
  std::map<std::string, std::unique_ptr<std::FILE, FileCloser>> files_;
  std::unordered_map<std::string, std::uint32_t> material_index_;
  std::unordered_map<std::string, std::uint32_t> mesh_index_;
  std::uint64_t geometry_bytes_ = 0;
};

Scene SceneReader::read(const Json& root, const std::string& source_name) {
  if (!root.is_object())
    throw Error(bad, source_name, "expected a JSON object at the top level, got " + type_phrase(root));
  Scene scene;
  // The version first: a newer file may well use keys this build does not know.
  const Json* version = find(root, "illum");
  if (!version) fail("illum", "required but missing (the format version; this build reads version 1)");
  scene.version = int_field(*version, "illum");
  check_version(scene.version, bad);
  check_keys(root, "", {"illum", "camera", "ambient", "background", "materials", "lights", "objects", "meshes", "render"});

  scene.camera = read_camera(require(root, "", "camera"));
  if (const Json* a = find(root, "ambient")) scene.ambient = rgb(*a, "ambient");
  if (const Json* b = find(root, "background")) scene.background = rgb(*b, "background");

  const Json& materials = require(root, "", "materials");
  if (!materials.is_array()) fail("materials", "expected an array of materials, got " + type_phrase(materials));
  scene.materials.reserve(materials.size());
  for (std::size_t i = 0; i < materials.size(); ++i) {
    scene.materials.push_back(read_material(materials[i], element("materials", i)));
    material_index_.emplace(scene.materials.back().name, static_cast<std::uint32_t>(i));
  }

  if (const Json* lights = find(root, "lights")) {
    if (!lights->is_array()) fail("lights", "expected an array of lights, got " + type_phrase(*lights));
    scene.lights.reserve(lights->size());
    for (std::size_t i = 0; i < lights->size(); ++i)
      scene.lights.push_back(read_light((*lights)[i], element("lights", i)));
  }

  if (const Json* meshes = find(root, "meshes")) read_meshes(*meshes, scene);
  const Json& objects = require(root, "", "objects");
  if (!objects.is_array()) fail("objects", "expected an array of objects, got " + type_phrase(objects));
  scene.objects.reserve(objects.size());
  for (std::size_t i = 0; i < objects.size(); ++i)
    scene.objects.push_back(read_object(objects[i], element("objects", i)));

  if (const Json* render = find(root, "render")) scene.render = read_render(*render);
  return scene;
}

Camera SceneReader::read_camera(const Json& j) {
  const std::string path = "camera";
  expect_object(j, path);
  check_keys(j, path, {"type", "position", "look_at", "up", "matrix", "fov_y", "ortho_height", "resolution", "near", "far"});
  Camera camera;
  if (const Json* type = find(j, "type"))
    camera.projection = choice(*type, "camera.type", {"perspective", "orthographic"}) == 0
                            ? Camera::Projection::perspective
                            : Camera::Projection::orthographic;
  const Json* position = find(j, "position");
  const Json* look_at = find(j, "look_at");
  const Json* up = find(j, "up");
  const Json* m = find(j, "matrix");
  const bool any_of_three = position || look_at || up;
  if (m && any_of_three) fail(path, "give position, look_at and up, or matrix, not both");
  if (m) {
    camera.world_from_camera = rigid_camera_matrix(matrix(*m, "camera.matrix"), bad);
  } else if (position && look_at && up) {
    camera.world_from_camera = look_at_matrix(vec3(*position, "camera.position"), vec3(*look_at, "camera.look_at"),
                                              vec3(*up, "camera.up"), bad);
  } else {
    std::string missing;
    for (const auto& [value, name] : {std::pair{position, "position"}, {look_at, "look_at"}, {up, "up"}})
      if (!value) missing += (missing.empty() ? "" : ", ") + std::string(name);
    fail(path, "give position, look_at and up, or matrix" +
                   (any_of_three ? " (" + missing + " missing)" : std::string(" (neither is there)")));
  }
  if (const Json* v = find(j, "fov_y")) camera.fov_y = number(*v, "camera.fov_y");
  if (const Json* v = find(j, "ortho_height")) camera.ortho_height = number(*v, "camera.ortho_height");
  if (const Json* v = find(j, "resolution")) {
    if (!v->is_array() || v->size() != 2)
      fail("camera.resolution", "expected [width, height] in pixels, got " + type_phrase(*v));
    camera.width = int_field((*v)[0], "camera.resolution[0]");
    camera.height = int_field((*v)[1], "camera.resolution[1]");
  }
  if (const Json* v = find(j, "near")) camera.near = number(*v, "camera.near");
  if (const Json* v = find(j, "far")) camera.far = number(*v, "camera.far");
  return camera;
}

Material SceneReader::read_material(const Json& j, const std::string& path) {
  expect_object(j, path);
  check_keys(j, path, {"name", "kd", "ks", "n", "ka", "emission", "reflect", "transmit", "ior", "tint", "fresnel",
                       "kd_texture", "ks_texture", "n_texture", "emission_texture"});
  Material m;
  m.name = string(require(j, path, "name"), child(path, "name"));
  if (const Json* v = find(j, "kd")) m.kd = rgb(*v, child(path, "kd"));
  if (const Json* v = find(j, "ks")) m.ks = rgb(*v, child(path, "ks"));
  if (const Json* v = find(j, "n")) m.n = number(*v, child(path, "n"));
  if (const Json* v = find(j, "ka")) m.ka = rgb(*v, child(path, "ka"));
  if (const Json* v = find(j, "emission")) m.emission = rgb(*v, child(path, "emission"));
  // A number means grey, an RGB triple a coloured reflection (extension).
  if (const Json* v = find(j, "reflect"))
    m.reflect = v->is_number() ? Rgb(number(*v, child(path, "reflect"))) : rgb(*v, child(path, "reflect"));
  if (const Json* v = find(j, "transmit")) m.transmit = number(*v, child(path, "transmit"));
  if (const Json* v = find(j, "ior")) m.ior = number(*v, child(path, "ior"));
  if (const Json* v = find(j, "tint")) m.tint = rgb(*v, child(path, "tint"));
  if (const Json* v = find(j, "fresnel")) m.fresnel = boolean(*v, child(path, "fresnel"));
  const std::pair<const char*, std::optional<TextureRef>*> textures[] = {
      {"kd_texture", &m.kd_texture}, {"ks_texture", &m.ks_texture},
      {"n_texture", &m.n_texture}, {"emission_texture", &m.emission_texture}};
  for (const auto& [key, slot] : textures)
    if (const Json* v = find(j, key)) *slot = read_texture(*v, child(path, key));
  return m;
}

TextureRef SceneReader::read_texture(const Json& j, const std::string& path) {
  expect_object(j, path);
  check_keys(j, path, {"uri", "color_space", "wrap", "uv_transform"});
  TextureRef t;
  const std::string uri_path = child(path, "uri");
  const std::string& uri = string(require(j, path, "uri"), uri_path);
  const fs::path relative = relative_uri(uri, uri_path, "image", "texture");
  std::error_code ec;
  const fs::path full = (fs::absolute(base_dir_, ec) / relative).lexically_normal();
  // A missing image is reported here, with the material's path, rather than
  // when a render first looks it up.
  const fs::file_status status = fs::status(full, ec);
  if (!fs::exists(status))
    throw Error(Status::io_error, uri_path, "\"" + uri + "\" does not exist (looked for " + full.string() + ")");
  if (!fs::is_regular_file(status))
    throw Error(Status::io_error, uri_path, "\"" + uri + "\" is not a regular file");
  t.file = full.string();
  if (const Json* v = find(j, "color_space"))
    t.color_space = static_cast<TextureRef::ColorSpace>(choice(*v, child(path, "color_space"), {"srgb", "raw"}));
  if (const Json* v = find(j, "wrap"))
    t.wrap = static_cast<TextureRef::Wrap>(choice(*v, child(path, "wrap"), {"repeat", "clamp", "mirror"}));
  if (const Json* v = find(j, "uv_transform")) read_uv_transform(*v, child(path, "uv_transform"), t);
  return t;
}

Light SceneReader::read_light(const Json& j, const std::string& path) {
  expect_object(j, path);
  check_keys(j, path, {"type", "position", "direction", "color", "ambient", "diffuse", "specular", "attenuation",
                       "falloff", "cutoff", "exponent", "eye_space", "area"});
  const std::size_t type = choice(require(j, path, "type"), child(path, "type"), {"point", "directional", "spot"});
  const char* type_text = type == 0 ? "a point light" : type == 1 ? "a directional light" : "a spot light";
  // Keys of another kind of light are a mistake (a wrong type, most likely),
  // not something to ignore.
  auto not_for_this_type = [&](const char* key, const char* which) {
    if (find(j, key)) fail(child(path, key), std::string(type_text) + " has no " + key + " (only " + which + " do)");
  };
  auto direction = [&]() {
    const std::string p = child(path, "direction");
    const glm::vec3 d = vec3(require(j, path, "direction"), p);
    // The length in double so that large components do not overflow; a zero
    // vector stays zero and validate_scene names it.
    const double length = std::sqrt(double(d.x) * d.x + double(d.y) * d.y + double(d.z) * d.z);
    return length > 0.0 ? glm::vec3(glm::dvec3(d) / length) : d;
  };
  Light light;
  if (type == 0) {
    not_for_this_type("direction", "directional and spot lights");
    not_for_this_type("cutoff", "spot lights");
    not_for_this_type("exponent", "spot lights");
    light.kind = PointLight{vec3(require(j, path, "position"), child(path, "position"))};
  } else if (type == 1) {
    not_for_this_type("position", "point and spot lights");
    not_for_this_type("cutoff", "spot lights");
    not_for_this_type("exponent", "spot lights");
    light.kind = DirectionalLight{direction()};
  } else {
    SpotLight spot;
    spot.position = vec3(require(j, path, "position"), child(path, "position"));
    spot.direction = direction();
    spot.cutoff = number(require(j, path, "cutoff"), child(path, "cutoff"));
    if (const Json* v = find(j, "exponent")) spot.exponent = number(*v, child(path, "exponent"));
    light.kind = spot;
  }
  if (const Json* v = find(j, "color")) light.color = rgb(*v, child(path, "color"));
  if (const Json* v = find(j, "ambient")) light.ambient = rgb(*v, child(path, "ambient"));
  if (const Json* v = find(j, "diffuse")) light.diffuse = rgb(*v, child(path, "diffuse"));
  if (const Json* v = find(j, "specular")) light.specular = rgb(*v, child(path, "specular"));
  if (const Json* v = find(j, "attenuation"))
    light.attenuation = triple(*v, child(path, "attenuation"), "[kc, kl, kq]");
  if (const Json* v = find(j, "falloff"))
    light.falloff = choice(*v, child(path, "falloff"), {"none", "linear"}) == 0 ? Falloff::none : Falloff::linear;
  if (const Json* v = find(j, "eye_space")) light.eye_space = boolean(*v, child(path, "eye_space"));
  if (const Json* v = find(j, "area")) {
    if (type == 1) fail(child(path, "area"), "a directional light has no area (only point and spot lights do)");
    const std::string ap = child(path, "area");
    expect_object(*v, ap);
    check_keys(*v, ap, {"shape", "u", "v"});
    LightArea area;
    area.shape = choice(require(*v, ap, "shape"), child(ap, "shape"), {"rectangle", "disk"}) == 0
                     ? LightArea::Shape::rectangle
                     : LightArea::Shape::disk;
    area.u = vec3(require(*v, ap, "u"), child(ap, "u"));
    area.v = vec3(require(*v, ap, "v"), child(ap, "v"));
    light.area = area;
  }
  return light;
}

Object SceneReader::read_object(const Json& j, const std::string& path) {
  expect_object(j, path);
  check_keys(j, path, {"name", "material", "materials", "transform", "mesh", "instance_of"});
  Object object;
  object.name = string(require(j, path, "name"), child(path, "name"));

  auto resolve_material = [&](const Json& name, const std::string& name_path) {
    const std::string& text = string(name, name_path);
    const auto it = material_index_.find(text);
    if (it == material_index_.end()) fail(name_path, "no material is named \"" + text + "\"");
    return it->second;
  };
  const Json* material = find(j, "material");
  const Json* materials = find(j, "materials");
  if (material && materials) fail(path, "give material or materials, not both");
  if (material) {
    object.materials.push_back(resolve_material(*material, child(path, "material")));
  } else if (materials) {
    const std::string list = child(path, "materials");
    if (!materials->is_array()) fail(list, "expected an array of material names, got " + type_phrase(*materials));
    if (materials->empty()) fail(list, "is empty (an object needs at least one material)");
    for (std::size_t k = 0; k < materials->size(); ++k)
      object.materials.push_back(resolve_material((*materials)[k], element(list, k)));
  } else {
    fail(child(path, "material"), "required but missing (or give materials with mesh.material_indices)");
  }

  if (const Json* t = find(j, "transform")) object.world_from_object = matrix(*t, child(path, "transform"));

  const Json* instance_of = find(j, "instance_of");
  const Json* mesh = find(j, "mesh");
  if (instance_of && mesh) fail(path, "give mesh or instance_of, not both");
  if (instance_of) {
    const std::string name_path = child(path, "instance_of");
    const std::string& text = string(*instance_of, name_path);
    const auto it = mesh_index_.find(text);
    if (it == mesh_index_.end()) fail(name_path, "no mesh named \"" + text + "\" (in the top-level meshes)");
    object.instance_of = it->second;
    return object;
  }
  if (!mesh) fail(child(path, "mesh"), "required but missing (or give instance_of, the name of a shared mesh)");
  const std::string mesh_path = child(path, "mesh");
  read_mesh(*mesh, mesh_path, object.mesh);
  if (!materials && !object.mesh.material_indices.empty())
    fail(child(mesh_path, "material_indices"), "needs the object's list of materials (" + child(path, "materials") + ")");
  return object;
}

// The arrays of a mesh (an object's `mesh` or a shared one).
void SceneReader::read_mesh(const Json& j, const std::string& mesh_path, Mesh& out, bool named) {
  const Json& mesh = expect_object(j, mesh_path);
  if (named)
    check_keys(mesh, mesh_path, {"name", "positions", "triangles", "normals", "material_indices", "uvs"});
  else
    check_keys(mesh, mesh_path, {"positions", "triangles", "normals", "material_indices", "uvs"});
  read_array<float>(require(mesh, mesh_path, "positions"), child(mesh_path, "positions"), out.positions,
                    "each vertex has x, y, z");
  read_array<std::uint32_t>(require(mesh, mesh_path, "triangles"), child(mesh_path, "triangles"), out.triangles,
                            "each triangle has three vertex indices");
  if (const Json* n = find(mesh, "normals"))
    read_array<float>(*n, child(mesh_path, "normals"), out.normals, "each normal has x, y, z");
  if (const Json* uv = find(mesh, "uvs"))
    read_array<float>(*uv, child(mesh_path, "uvs"), out.uvs, "each corner has u, v");
  if (const Json* slots = find(mesh, "material_indices"))
    read_array<std::uint32_t>(*slots, child(mesh_path, "material_indices"), out.material_indices, "");
}

// The top-level `meshes` (extension): shared meshes, named for instance_of.
void SceneReader::read_meshes(const Json& j, Scene& scene) {
  if (!j.is_array()) fail("meshes", "expected an array of meshes, got " + type_phrase(j));
  scene.meshes.resize(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string path = element("meshes", i);
    SharedMesh& shared = scene.meshes[i];
    shared.name = string(require(expect_object(j[i], path), path, "name"), child(path, "name"));
    if (!mesh_index_.emplace(shared.name, static_cast<std::uint32_t>(i)).second)
      fail(child(path, "name"), "\"" + shared.name + "\" is also the name of an earlier mesh (mesh names must be unique)");
    read_mesh(j[i], path, shared.mesh, true);
  }
}

RenderSettings SceneReader::read_render(const Json& j) {
  const std::string path = "render";
  expect_object(j, path);
  check_keys(j, path, {"method", "model", "shading", "local_viewer", "two_sided", "samples", "max_depth", "threads",
                       "radiosity", "normal_weighting", "region", "area_samples"});
  RenderSettings r;
  if (const Json* v = find(j, "method"))
    r.method = static_cast<Method>(choice(*v, "render.method", {"raster", "raytrace", "radiosity"}));
  if (const Json* v = find(j, "model")) r.model = static_cast<Model>(choice(*v, "render.model", {"phong", "opengl"}));
  if (const Json* v = find(j, "shading"))
    r.shading = static_cast<Shading>(choice(*v, "render.shading", {"flat", "gouraud", "phong"}));
  if (const Json* v = find(j, "local_viewer")) r.local_viewer = boolean(*v, "render.local_viewer");
  if (const Json* v = find(j, "two_sided")) r.two_sided = boolean(*v, "render.two_sided");
  if (const Json* v = find(j, "samples")) r.samples = int_field(*v, "render.samples");
  if (const Json* v = find(j, "max_depth")) r.max_depth = int_field(*v, "render.max_depth");
  if (const Json* v = find(j, "threads")) r.threads = int_field(*v, "render.threads");
  if (const Json* v = find(j, "area_samples")) r.area_samples = int_field(*v, "render.area_samples");
  if (const Json* v = find(j, "normal_weighting"))
    r.normal_weighting =
        static_cast<NormalWeighting>(choice(*v, "render.normal_weighting", {"equal", "area", "angle"}));
  if (const Json* v = find(j, "radiosity")) r.radiosity = read_radiosity(*v);
  if (const Json* v = find(j, "region")) {
    const std::string rp = "render.region";
    expect_object(*v, rp);
    check_keys(*v, rp, {"x", "y", "width", "height"});
    PixelRegion region;
    int* fields[] = {&region.x, &region.y, &region.width, &region.height};
    const char* names[] = {"x", "y", "width", "height"};
    for (int k = 0; k < 4; ++k) {
      const Json* x = find(*v, names[k]);
      if (!x) fail(child(rp, names[k]), "is missing (a region needs x, y, width and height, in pixels)");
      *fields[k] = int_field(*x, child(rp, names[k]));
    }
    r.region = region;
  }
  return r;
}

RadiositySettings SceneReader::read_radiosity(const Json& j) {
  const std::string path = "render.radiosity";
  expect_object(j, path);
  check_keys(j, path, {"max_patch_size", "tolerance", "max_iterations", "display", "link_error", "max_levels",
                       "cluster_distance", "visibility_rays"});
  RadiositySettings r;
  if (const Json* x = find(j, "display"))
    r.display = static_cast<RadiosityDisplay>(choice(*x, child(path, "display"), {"two_pass", "gouraud"}));
  if (const Json* x = find(j, "max_patch_size")) r.max_patch_size = number(*x, child(path, "max_patch_size"));
  if (const Json* x = find(j, "tolerance")) r.tolerance = number(*x, child(path, "tolerance"));
  if (const Json* x = find(j, "max_iterations")) r.max_iterations = int_field(*x, child(path, "max_iterations"));
  if (const Json* x = find(j, "link_error")) r.link_error = number(*x, child(path, "link_error"));
  if (const Json* x = find(j, "max_levels")) r.max_levels = int_field(*x, child(path, "max_levels"));
  if (const Json* x = find(j, "cluster_distance")) r.cluster_distance = number(*x, child(path, "cluster_distance"));
  if (const Json* x = find(j, "visibility_rays")) r.visibility_rays = int_field(*x, child(path, "visibility_rays"));
  return r;
}

void SceneReader::reserve_geometry(std::uint64_t count, std::uint64_t size, const std::string& path) {
  check_memory(count, size, path, "its " + std::to_string(count) + " values");
  geometry_bytes_ += count * size;
  check_memory(geometry_bytes_, 1, path, "the scene's geometry up to here");
}

template <class T>
T SceneReader::inline_value(const Json& j, const std::string& path, std::size_t i) {
  if constexpr (std::is_same_v<T, float>) {
    // Values are checked for finiteness afterwards, in one tight pass.
    if (const float* f = j.get_ptr<const float*>()) return *f;
    if (const std::uint64_t* u = j.get_ptr<const std::uint64_t*>()) return static_cast<float>(*u);
    if (const std::int64_t* s = j.get_ptr<const std::int64_t*>()) return static_cast<float>(*s);
    fail(element(path, i), "expected a number, got " + type_phrase(j));
  } else {
    if (const std::uint64_t* u = j.get_ptr<const std::uint64_t*>())
      if (*u <= UINT32_MAX) return static_cast<std::uint32_t>(*u);
    if (const std::int64_t* s = j.get_ptr<const std::int64_t*>())
      if (*s >= 0 && *s <= INT64_C(4294967295)) return static_cast<std::uint32_t>(*s);
    if (const float* f = j.get_ptr<const float*>())
      if (*f >= 0.0f && *f <= 4294967295.0f && *f == std::floor(*f)) return static_cast<std::uint32_t>(*f);
    fail(element(path, i), "expected an index (a whole number from 0 to 4294967295), got " + type_phrase(j));
  }
}

template <class T, class V>
T* SceneReader::sized_for(std::size_t count, const std::string& path, std::vector<V>& out, const char* group_meaning) {
  constexpr std::size_t group = sizeof(V) / sizeof(T);
  if (count % group != 0)
    fail(path, std::to_string(count) + " values is not a multiple of " + std::to_string(group) + " (" + group_meaning + ")");
  reserve_geometry(count, sizeof(T), path);
  resize_for_bulk(out, count / group);
  return reinterpret_cast<T*>(out.data());
}

template <class T, class V>
void SceneReader::read_array(const Json& j, const std::string& path, std::vector<V>& out, const char* group_meaning) {
  if (j.is_object()) return read_buffer<T>(j, path, out, group_meaning);
  if (j.is_binary()) return read_compact<T>(numbers_[j.get_binary().subtype()], path, out, group_meaning);
  if (!j.is_array())
    fail(path, "expected a flat array of numbers or a buffer {\"uri\", \"byte_offset\", \"count\"}, got " +
                   type_phrase(j));
  const std::size_t count = j.size();
  T* values = sized_for<T>(count, path, out, group_meaning);
  const auto& array = j.template get_ref<const Json::array_t&>();
  for (std::size_t i = 0; i < count; ++i) values[i] = inline_value<T>(array[i], path, i);
}

template <class T, class V>
void SceneReader::read_compact(const std::vector<double>& numbers, const std::string& path, std::vector<V>& out,
                               const char* group_meaning) {
  const std::size_t count = numbers.size();
  T* values = sized_for<T>(count, path, out, group_meaning);
  if constexpr (std::is_same_v<T, float>) {
    // Exact: each number was a float, or an integer rounded here as it would
    // be from the text.
    for (std::size_t i = 0; i < count; ++i) values[i] = static_cast<float>(numbers[i]);
  } else {
    bool all_indices = true;
    for (std::size_t i = 0; i < count; ++i) {
      const double d = numbers[i];
      const bool ok = d >= 0.0 && d <= 4294967295.0 && d == std::floor(d);
      all_indices &= ok;
      values[i] = ok ? static_cast<std::uint32_t>(d) : 0u;
    }
    if (!all_indices)
      for (std::size_t i = 0; i < count; ++i) {
        const double d = numbers[i];
        if (!(d >= 0.0 && d <= 4294967295.0 && d == std::floor(d)))
          fail(element(path, i), "expected an index (a whole number from 0 to 4294967295), got the number " +
                                     (d == std::floor(d) && std::fabs(d) < 9e18
                                          ? std::to_string(static_cast<std::int64_t>(d))
                                          : format_number(static_cast<float>(d))));
      }
  }
}

template <class T, class V>
void SceneReader::read_buffer(const Json& j, const std::string& path, std::vector<V>& out, const char* group_meaning) {
  constexpr std::size_t group = sizeof(V) / sizeof(T);
  check_keys(j, path, {"uri", "byte_offset", "count"});
  const std::string uri_path = child(path, "uri");
  const std::string& uri = string(require(j, path, "uri"), uri_path);
  const std::string count_path = child(path, "count");
  const std::int64_t count = integer(require(j, path, "count"), count_path);
  if (count < 0) fail(count_path, std::to_string(count) + " is negative");
  std::int64_t offset = 0;
  if (const Json* o = find(j, "byte_offset")) {
    offset = integer(*o, child(path, "byte_offset"));
    if (offset < 0) fail(child(path, "byte_offset"), std::to_string(offset) + " is negative");
  }
  if (static_cast<std::uint64_t>(count) % group != 0)
    fail(count_path, std::to_string(count) + " values is not a multiple of " + std::to_string(group) + " (" + group_meaning + ")");
  // Declared sizes against the cap before the file is even opened.
  reserve_geometry(static_cast<std::uint64_t>(count), sizeof(T), path);

  const fs::path file = resolve_uri(uri, uri_path);
  std::FILE* f = open_buffer_file(file, uri, uri_path);
  std::error_code ec;
  const std::uintmax_t file_size = fs::file_size(file, ec);
  if (ec) throw Error(Status::io_error, uri_path, "cannot read the size of \"" + uri + "\": " + ec.message());
  const std::uint64_t bytes = static_cast<std::uint64_t>(count) * sizeof(T);
  if (static_cast<std::uint64_t>(offset) > file_size || bytes > file_size - static_cast<std::uint64_t>(offset))
    fail(path, "\"" + uri + "\" is too short: the buffer needs bytes " + std::to_string(offset) + " to " +
                   std::to_string(static_cast<std::uint64_t>(offset) + bytes) + " (" + std::to_string(count) +
                   " values of " + std::to_string(sizeof(T)) + " bytes from byte_offset " + std::to_string(offset) +
                   ") but the file has " + std::to_string(file_size) + " bytes");

  resize_for_bulk(out, static_cast<std::size_t>(count) / group);
  if (count == 0) return;
  if (fseeko(f, static_cast<off_t>(offset), SEEK_SET) != 0 || std::fread(out.data(), 1, bytes, f) != bytes)
    throw Error(Status::io_error, uri_path, "cannot read \"" + uri + "\": " + std::strerror(errno));
  if constexpr (std::endian::native == std::endian::big) {
    // The format's buffers are little-endian.
    T* values = reinterpret_cast<T*>(out.data());
    for (std::int64_t i = 0; i < count; ++i) values[i] = byteswap_value(values[i]);
  }
}

// True when `inner` is `outer` or lies below it; both canonical.
bool is_inside(const fs::path& outer, const fs::path& inner) {
  auto o = outer.begin(), i = inner.begin();
  for (; o != outer.end(); ++o, ++i) {
    if (o->empty() && std::next(o) == outer.end()) break;  // a trailing separator
    if (i == inner.end() || *o != *i) return false;
  }
  return true;
}

fs::path SceneReader::resolve_uri(const std::string& uri, const std::string& path) {
  const fs::path relative = relative_uri(uri, path, "buffer", "buffer");
  std::error_code ec;
  if (canonical_base_.empty()) {
    canonical_base_ = fs::weakly_canonical(fs::absolute(base_dir_, ec), ec);
    if (ec) throw Error(Status::io_error, path, "cannot resolve the scene's folder: " + ec.message());
  }
  // weakly_canonical follows symlinks, so a link that points out of the
  // folder is caught as surely as "../".
  const fs::path full = fs::weakly_canonical(canonical_base_ / relative, ec);
  if (ec) throw Error(Status::io_error, path, "cannot resolve \"" + uri + "\": " + ec.message());
  if (!is_inside(canonical_base_, full))
    fail(path, "\"" + uri + "\" leaves the scene file's folder (buffers must lie inside " + canonical_base_.string() + ")");
  return full;
}

std::FILE* SceneReader::open_buffer_file(const fs::path& file, const std::string& uri, const std::string& path) {
  const std::string key = file.string();
  if (const auto it = files_.find(key); it != files_.end()) return it->second.get();
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (!fs::exists(status))
    throw Error(Status::io_error, path, "\"" + uri + "\" does not exist (looked for " + key + ")");
  if (!fs::is_regular_file(status)) throw Error(Status::io_error, path, "\"" + uri + "\" is not a regular file");
  std::FILE* f = std::fopen(key.c_str(), "rb");
  if (!f) throw Error(Status::io_error, path, "cannot open \"" + uri + "\": " + std::strerror(errno));
  files_.emplace(key, std::unique_ptr<std::FILE, FileCloser>(f));
  return f;
}

// A rough bound on parsing `bytes` of JSON: a JSON value is 16 bytes and the
// shortest array element ("0,") two characters.
void check_json_size(std::uint64_t bytes, const std::string& where) {
  check_memory(bytes, 8, where, "parsing " + std::to_string(bytes) + " bytes of JSON");
}

}  // namespace

ValidScene parse_scene(std::string_view json_text, const std::filesystem::path& base_dir,
                       const std::string& source_name) {
  check_json_size(json_text.size(), source_name);
  Json root;
  NumberArrays numbers;
  DomBuilder builder(root, numbers, json_text, source_name);
  Json::sax_parse(json_text.begin(), json_text.end(), &builder);
  // The structure here, every value rule once in validate_scene.
  return ValidScene(SceneReader(base_dir, numbers).read(root, source_name), bad);
}

ValidScene read_scene_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(Status::io_error, name, "is a folder, not a scene file");
  // Before the text is read at all.
  if (const std::uintmax_t size = std::filesystem::file_size(path, ec); !ec) check_json_size(size, name);
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(name.c_str(), "rb"));
  if (!f) throw Error(Status::io_error, name, std::string("cannot open: ") + std::strerror(errno));
  std::string text;
  char buf[1 << 16];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f.get())) > 0;) text.append(buf, n);
  if (std::ferror(f.get())) throw Error(Status::io_error, name, std::string("cannot read: ") + std::strerror(errno));
  return parse_scene(text, path.parent_path(), name);
}

}  // namespace illum
