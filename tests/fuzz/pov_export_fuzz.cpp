// Fuzzes the POV-Ray-facing text path (povray_compare): a scene whose names
// are arbitrary bytes (quotes, newlines, '#', braces, UTF-8, NUL) and whose
// numbers are arbitrary floats, plus arbitrary ini file names, is exported to
// SDL and an ini file. A scene that validate_scene refuses is skipped (the
// exporter only sees validated scenes); the export itself may only throw
// illum::Error. What comes out must stay inert text whatever the names were:
//  - printable ASCII and '\n' only;
//  - outside `//` comments, balanced braces and no quote;
//  - every directive is `#version 3.7;` or `#declare <identifier> =`;
//  - every ini line is a comment or Key=Value, with quotes only around the
//    two file names (and those only of [A-Za-z0-9_.+-]).
// A violation aborts, so libFuzzer records the input.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "core/geometry/scene_geometry.h"
#include "core/scene/scene.h"
#include "core/scene/scene_io.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"
#include "povray_compare/pov_text.h"
#include "povray_compare/sdl_writer.h"

namespace {

struct Reader {
  const std::uint8_t* data;
  std::size_t size, pos = 0;
  std::uint8_t byte() { return pos < size ? data[pos++] : 0; }
  float raw_float() {
    float v = 0.0f;
    if (pos + sizeof v <= size) {
      std::memcpy(&v, data + pos, sizeof v);
      pos += sizeof v;
    } else {
      pos = size;
    }
    return v;
  }
  // Mostly in-range values (so that scenes pass validation and reach the
  // writer), sometimes raw bits (NaN, huge, denormal, negative zero).
  float value(float lo, float hi) {
    const std::uint8_t b = byte();
    if (b >= 240) return raw_float();
    return lo + (hi - lo) * static_cast<float>(b) / 239.0f;
  }
  illum::Rgb colour() { return {value(0, 1), value(0, 1), value(0, 1)}; }
  glm::vec3 point() { return {value(-4, 4), value(-4, 4), value(-4, 4)}; }
  // Unit when it can be (the reader normalizes a file's directions).
  glm::vec3 direction() {
    const glm::vec3 d = point();
    const float length = glm::length(d);
    return length > 0.0f ? d / length : d;
  }
  std::string text() {
    const std::size_t n = byte() % 48;
    std::string s;
    for (std::size_t i = 0; i < n && pos < size; ++i) s += static_cast<char>(data[pos++]);
    return s;
  }
};

[[noreturn]] void fail(const char* what, const std::string& text) {
  std::fprintf(stderr, "pov_export_fuzz: %s\n----\n%s\n----\n", what, text.c_str());
  std::abort();
}

bool is_ident(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

void check_printable(const std::string& text, const char* which) {
  for (char c : text)
    if (c != '\n' && (c < 0x20 || c > 0x7e)) fail(which, text);
}

void check_sdl(const std::string& sdl) {
  check_printable(sdl, "SDL holds a byte that is not printable ASCII");
  long depth = 0;
  std::size_t begin = 0;
  while (begin < sdl.size()) {
    std::size_t end = sdl.find('\n', begin);
    if (end == std::string::npos) end = sdl.size();
    std::string_view line(sdl.data() + begin, end - begin);
    const std::size_t comment = line.find("//");
    const std::string_view code = line.substr(0, comment);
    const std::size_t first = code.find_first_not_of(' ');
    if (first != std::string_view::npos && code[first] == '#') {
      const std::string_view directive = code.substr(first);
      if (directive.rfind("#version 3.7;", 0) != 0) {
        if (directive.rfind("#declare ", 0) != 0) fail("SDL holds an unexpected directive", std::string(line));
        std::size_t i = 9;
        while (i < directive.size() && is_ident(directive[i])) ++i;
        if (i == 9 || directive.substr(i, 3) != " = ") fail("SDL #declare of a non-identifier", std::string(line));
      }
    }
    for (std::size_t i = 0; i < code.size(); ++i) {
      const char c = code[i];
      if (c == '"') fail("SDL holds a quote outside a comment", std::string(line));
      if (c == '#' && i != first) fail("SDL holds '#' inside a line", std::string(line));
      depth += c == '{' ? 1 : c == '}' ? -1 : 0;
      if (depth < 0) fail("SDL closes a brace it never opened", std::string(line));
    }
    begin = end + 1;
  }
  if (depth != 0) fail("SDL braces do not balance", sdl);
}

void check_ini(const std::string& ini) {
  check_printable(ini, "ini holds a byte that is not printable ASCII");
  std::size_t begin = 0;
  while (begin < ini.size()) {
    std::size_t end = ini.find('\n', begin);
    if (end == std::string::npos) end = ini.size();
    const std::string line = ini.substr(begin, end - begin);
    begin = end + 1;
    if (line.empty() || line[0] == ';') continue;
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos || eq == 0) fail("ini line is not Key=Value", line);
    for (std::size_t i = 0; i < eq; ++i)
      if (!is_ident(line[i])) fail("ini key is not an identifier", line);
    const std::string value = line.substr(eq + 1);
    if (value.find('"') != std::string::npos) {
      if (value.size() < 2 || value.front() != '"' || value.back() != '"') fail("ini value half quoted", line);
      for (std::size_t i = 1; i + 1 < value.size(); ++i) {
        const char c = value[i];
        if (!is_ident(c) && c != '.' && c != '+' && c != '-') fail("ini file name holds a bad character", line);
      }
    }
  }
}

void check_identifier_functions(Reader& in) {
  const std::string name = in.text();
  const std::string id = illum::pov::identifier("T", name, in.byte());
  for (char c : id)
    if (!is_ident(c)) fail("identifier() kept a non-identifier character", id);
  if (id.size() > 2 + 24 + 1 + 3) fail("identifier() is longer than documented", id);
  const std::string comment = illum::pov::comment_text(name);
  if (comment.size() > 60) fail("comment_text() is longer than 60 characters", comment);
  for (char c : comment)
    if (!(is_ident(c) || c == ' ' || c == '-' || c == '.' || c == ',' || c == ':' || c == '(' || c == ')'))
      fail("comment_text() kept a character it must replace", comment);
  const float f = in.raw_float();
  try {
    const std::string s = illum::pov::number(f);
    if (std::strtof(s.c_str(), nullptr) != f) fail("number() does not read back as the same float", s);
  } catch (const illum::Error& e) {
    if (f == f && f - f == 0.0f) fail("number() refused a finite float", e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool init = [] {
    illum::set_memory_limit_bytes(256ull << 20);
    return true;
  }();
  (void)init;
  Reader in{data, size};
  check_identifier_functions(in);

  illum::Scene scene;
  const std::uint8_t flags = in.byte();
  scene.camera.projection = (flags & 1) ? illum::Camera::Projection::orthographic
                                        : illum::Camera::Projection::perspective;
  scene.camera.world_from_camera[3] = glm::vec4(0.0f, 0.0f, 5.0f, 1.0f);
  scene.camera.fov_y = in.value(1, 179);
  scene.camera.ortho_height = in.value(0.1f, 10);
  scene.camera.width = 1 + in.byte() % 16;
  scene.camera.height = 1 + in.byte() % 16;
  scene.ambient = in.colour();
  scene.background = in.colour();
  scene.render.method = static_cast<illum::Method>(in.byte() % 3);
  scene.render.model = static_cast<illum::Model>(in.byte() % 2);
  scene.render.shading = static_cast<illum::Shading>(in.byte() % 3);
  scene.render.samples = 1 + in.byte() % 4;
  scene.render.max_depth = in.byte() % 4;
  scene.render.local_viewer = (flags & 2) != 0;
  scene.render.two_sided = (flags & 4) != 0;
  scene.render.radiosity.max_patch_size = in.value(0, 4);

  const int materials = 1 + in.byte() % 3;
  for (int m = 0; m < materials; ++m) {
    illum::Material mat;
    mat.name = in.text();
    mat.kd = in.colour();
    mat.ks = in.colour();
    mat.n = in.value(0, 200);
    if (in.byte() & 1) mat.ka = in.colour();
    mat.emission = in.colour() * in.value(0, 20);
    mat.reflect = illum::Rgb(in.value(0, 1));
    mat.transmit = in.value(0, 1);
    mat.ior = in.value(1, 3);
    mat.tint = in.colour();
    mat.fresnel = (in.byte() & 1) != 0;
    scene.materials.push_back(mat);
  }
  const int lights = in.byte() % 3;
  for (int l = 0; l < lights; ++l) {
    illum::Light light;
    const std::uint8_t type = in.byte() % 3;
    if (type == 0) light.kind = illum::PointLight{in.point()};
    if (type == 1) light.kind = illum::DirectionalLight{in.direction()};
    if (type == 2) light.kind = illum::SpotLight{in.point(), in.direction(), in.value(0, 90), in.value(0, 128)};
    light.color = in.colour();
    light.ambient = in.colour();
    light.attenuation = {in.value(0, 2), in.value(0, 2), in.value(0, 2)};
    light.falloff = (in.byte() & 1) ? illum::Falloff::linear : illum::Falloff::none;
    light.eye_space = (in.byte() & 1) != 0;
    scene.lights.push_back(light);
  }
  const int objects = 1 + in.byte() % 2;
  for (int o = 0; o < objects; ++o) {
    illum::Object object;
    object.name = in.text();
    object.materials.push_back(in.byte() % materials);
    if (in.byte() & 1) object.materials.push_back(in.byte() % materials);
    const int vertices = 3 + in.byte() % 6;
    for (int v = 0; v < vertices; ++v) object.mesh.positions.push_back(in.point());
    const int triangles = 1 + in.byte() % 6;
    for (int t = 0; t < triangles; ++t) {
      object.mesh.triangles.emplace_back(in.byte() % vertices, in.byte() % vertices, in.byte() % vertices);
      if (object.materials.size() > 1) object.mesh.material_indices.push_back(in.byte() % 2);
    }
    if (in.byte() & 1)
      for (int v = 0; v < vertices; ++v) object.mesh.normals.push_back(in.point());
    object.world_from_object[3] = glm::vec4(in.point(), 1.0f);
    scene.objects.push_back(object);
  }

  illum::pov::ExportOptions options;
  const std::uint8_t export_flags = in.byte();
  options.pass = (export_flags & 1) ? illum::pov::Pass::id : illum::pov::Pass::beauty;
  options.strict = (export_flags & 2) != 0;
  if (export_flags & 4) options.sdl_file = in.text();
  if (export_flags & 8) options.image_file = in.text();
  options.threads = in.byte() % 4;

  try {
    illum::validate_scene(scene);
  } catch (const illum::Error&) {
    return 0;
  }
  try {
    const illum::SceneGeometry geometry = illum::build_scene_geometry(scene, scene.render.normal_weighting);
    const illum::pov::SdlExport out = illum::pov::export_scene(scene, geometry, options);
    check_sdl(out.sdl);
    check_ini(out.ini);
  } catch (const illum::Error&) {
  }
  return 0;
}
