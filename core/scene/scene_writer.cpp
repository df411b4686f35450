// Writing a scene file (format version 1, tests/scenes/README.md). Every
// float is written as the shortest decimal that reads back (strtof) as the
// same float, so read(write(s)) == s bit for bit; the camera is written as
// its matrix. Files appear atomically: each is written to a temporary file in
// the same folder and renamed over the target only once complete.

#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "core/scene/scene_detail.h"
#include "core/scene/scene_io.h"
#include "core/util/temporary_file.h"

namespace illum {
namespace {

namespace fs = std::filesystem;
using namespace scene_detail;

// A file that exists under its name only once it is complete.
class AtomicFile {
 public:
  explicit AtomicFile(fs::path target) : target_(std::move(target)), temp_(target_) {
    file_ = std::fopen(temp_.path().c_str(), "wb");
    if (!file_)
      throw Error(Status::io_error, target_.string(),
                  std::string("cannot create a temporary file beside it: ") + std::strerror(errno));
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() {
    if (file_) std::fclose(file_);
  }

  // Bytes written so far.
  std::uint64_t size() const { return size_; }

  void write(const void* data, std::size_t bytes) {
    if (bytes == 0) return;
    if (std::fwrite(data, 1, bytes, file_) != bytes) fail_io("cannot write");
    size_ += bytes;
  }

  // Flushes and closes the temporary file; errors (a full disk) show here.
  void finish() {
    std::FILE* f = file_;
    file_ = nullptr;
    if (std::fflush(f) != 0) {
      std::fclose(f);
      fail_io("cannot write");
    }
    if (std::fclose(f) != 0) fail_io("cannot write");
  }

  // Renames the finished temporary file over the target.
  void commit() { temp_.commit(); }

 private:
  [[noreturn]] void fail_io(const char* what) {
    throw Error(Status::io_error, target_.string(), std::string(what) + ": " + std::strerror(errno));
  }

  fs::path target_;
  TemporaryFile temp_;
  std::FILE* file_ = nullptr;
  std::uint64_t size_ = 0;
};

void append_number(std::string& out, float value) {
  // "-0" would read back as the integer 0; "-0.0" keeps the sign bit.
  if (value == 0.0f && std::signbit(value)) {
    out += "-0.0";
    return;
  }
  char buf[32];
  const auto result = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, result.ptr);
}

void append_number(std::string& out, std::uint32_t value) {
  char buf[16];
  const auto result = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, result.ptr);
}

std::string json_string(const std::string& text) {
  return Json(text).dump(-1, ' ', false, Json::error_handler_t::replace);
}

// Indented JSON text: objects and matrices one entry per line, number
// vectors and mesh arrays on one line.
class Emitter {
 public:
  explicit Emitter(std::string& out) : out_(out) {}

  void open(char bracket) {
    out_ += bracket;
    first_.push_back(true);
  }
  void close(char bracket) {
    const bool empty = first_.back();
    first_.pop_back();
    if (!empty) newline();
    out_ += bracket;
  }
  void key(const char* name) {
    next();
    out_ += '"';
    out_ += name;
    out_ += "\": ";
  }
  // A key and its value: one call per member of the object `e` has open.
  void field(const char* name, const char* text) { key(name), string(text); }
  void field(const char* name, const std::string& text) { key(name), string(text); }
  void field(const char* name, bool value) { key(name), boolean(value); }
  void field(const char* name, int value) { key(name), integer(value); }
  void field(const char* name, float value) { key(name), number(value); }
  void field(const char* name, const glm::vec3& value) { key(name), vec3(value); }
  void item() { next(); }

  void raw(std::string_view text) { out_ += text; }
  void string(const std::string& text) { out_ += json_string(text); }
  void boolean(bool value) { out_ += value ? "true" : "false"; }
  void integer(long long value) { out_ += std::to_string(value); }
  void number(float value) { append_number(out_, value); }
  template <class T>
  void values(const T* data, std::size_t count) {
    out_ += '[';
    for (std::size_t i = 0; i < count; ++i) {
      if (i) out_ += ", ";
      append_number(out_, data[i]);
    }
    out_ += ']';
  }
  void vec3(const glm::vec3& v) { values(&v.x, 3); }
  // Rows of the matrix, from glm's columns: row r, column c is m[c][r].
  void matrix(const glm::mat4& m) {
    open('[');
    for (int r = 0; r < 4; ++r) {
      item();
      const float row[4] = {m[0][r], m[1][r], m[2][r], m[3][r]};
      values(row, 4);
    }
    close(']');
  }

 private:
  void next() {
    if (!first_.back()) out_ += ',';
    first_.back() = false;
    newline();
  }
  void newline() {
    out_ += '\n';
    out_.append(2 * first_.size(), ' ');
  }

  std::string& out_;
  std::vector<bool> first_;
};

// Where mesh arrays go: inline, or appended to the binary file as buffers.
class ArraySink {
 public:
  ArraySink(AtomicFile* bin, std::string uri) : bin_(bin), uri_(std::move(uri)) {}

  template <class T>
  void write(Emitter& e, const T* data, std::size_t count) {
    if (!bin_) return e.values(data, count);
    const std::uint64_t offset = bin_->size();
    static_assert(sizeof(T) == 4);
    if constexpr (std::endian::native == std::endian::little) {
      bin_->write(data, count * sizeof(T));
    } else {
      for (std::size_t i = 0; i < count; ++i) {
        unsigned char bytes[4];
        std::memcpy(bytes, data + i, 4);
        const unsigned char le[4] = {bytes[3], bytes[2], bytes[1], bytes[0]};
        bin_->write(le, 4);
      }
    }
    e.raw("{\"uri\": " + json_string(uri_) + ", \"byte_offset\": " + std::to_string(offset) +
          ", \"count\": " + std::to_string(count) + "}");
  }

 private:
  AtomicFile* bin_;
  std::string uri_;
};

void emit_camera(Emitter& e, const Camera& c) {
  e.open('{');
  e.field("type", projection_name(c.projection));
  e.key("matrix");
  e.matrix(c.world_from_camera);
  e.field("fov_y", c.fov_y);
  e.field("ortho_height", c.ortho_height);
  e.key("resolution");
  e.raw("[" + std::to_string(c.width) + ", " + std::to_string(c.height) + "]");
  e.field("near", c.near);
  e.field("far", c.far);
  e.close('}');
}

// The texture's file relative to `folder`, where the scene file goes (a
// lexical path: "../textures/wood.png" stays what the user laid out).
std::string texture_uri(const TextureRef& t, const fs::path& folder) {
  std::error_code ec;
  const fs::path file = fs::absolute(t.file, ec).lexically_normal();
  const fs::path base = fs::absolute(folder.empty() ? fs::path(".") : folder, ec).lexically_normal();
  const fs::path relative = file.lexically_relative(base);
  return (relative.empty() ? file : relative).generic_string();
}

void emit_texture(Emitter& e, const char* key, const std::optional<TextureRef>& t, const fs::path& folder) {
  if (!t) return;
  e.key(key);
  e.raw("{\"uri\": ");
  e.string(texture_uri(*t, folder));
  e.raw(", \"color_space\": ");
  e.string(color_space_name(t->color_space));
  e.raw(", \"wrap\": ");
  e.string(wrap_name(t->wrap));
  if (t->has_uv_transform()) {
    e.raw(", \"uv_transform\": [");
    for (int r = 0; r < 2; ++r) {
      if (r) e.raw(", ");
      e.vec3(t->uv_rows[r]);
    }
    e.raw("]");
  }
  e.raw("}");
}

void emit_material(Emitter& e, const Material& m, const fs::path& folder) {
  e.open('{');
  e.field("name", m.name);
  e.field("kd", m.kd);
  e.field("ks", m.ks);
  e.field("n", m.n);
  if (m.ka) e.field("ka", *m.ka);
  e.field("emission", m.emission);
  if (m.reflect.r == m.reflect.g && m.reflect.g == m.reflect.b)
    e.field("reflect", m.reflect.r);  // grey: a number, as format 1 without the extension reads it
  else
    e.field("reflect", m.reflect);
  e.field("transmit", m.transmit);
  e.field("ior", m.ior);
  e.field("tint", m.tint);
  e.field("fresnel", m.fresnel);
  emit_texture(e, "kd_texture", m.kd_texture, folder);
  emit_texture(e, "ks_texture", m.ks_texture, folder);
  emit_texture(e, "n_texture", m.n_texture, folder);
  emit_texture(e, "emission_texture", m.emission_texture, folder);
  e.close('}');
}

void emit_light(Emitter& e, const Light& light) {
  e.open('{');
  e.field("type", light_type_name(light.kind));
  if (const auto* p = std::get_if<PointLight>(&light.kind)) {
    e.field("position", p->position);
  } else if (const auto* d = std::get_if<DirectionalLight>(&light.kind)) {
    e.field("direction", d->direction);
  } else if (const auto* s = std::get_if<SpotLight>(&light.kind)) {
    e.field("position", s->position);
    e.field("direction", s->direction);
    e.field("cutoff", s->cutoff);
    e.field("exponent", s->exponent);
  }
  e.field("color", light.color);
  e.field("ambient", light.ambient);
  if (light.diffuse) e.field("diffuse", *light.diffuse);
  if (light.specular) e.field("specular", *light.specular);
  e.field("attenuation", light.attenuation);
  e.field("falloff", falloff_name(light.falloff));
  e.field("eye_space", light.eye_space);
  if (light.area) {
    e.key("area");
    e.open('{');
    e.field("shape", light.area->shape == LightArea::Shape::rectangle ? "rectangle" : "disk");
    e.field("u", light.area->u);
    e.field("v", light.area->v);
    e.close('}');
  }
  e.close('}');
}

// A mesh's arrays as the members of the object `e` has open.
void emit_mesh_arrays(Emitter& e, const Mesh& mesh, ArraySink& sink) {
  e.key("positions");
  sink.write(e, reinterpret_cast<const float*>(mesh.positions.data()), mesh.positions.size() * 3);
  e.key("triangles");
  sink.write(e, reinterpret_cast<const std::uint32_t*>(mesh.triangles.data()), mesh.triangles.size() * 3);
  if (!mesh.normals.empty()) {
    e.key("normals");
    sink.write(e, reinterpret_cast<const float*>(mesh.normals.data()), mesh.normals.size() * 3);
  }
  if (!mesh.material_indices.empty()) {
    e.key("material_indices");
    sink.write(e, mesh.material_indices.data(), mesh.material_indices.size());
  }
  if (!mesh.uvs.empty()) {
    e.key("uvs");
    sink.write(e, reinterpret_cast<const float*>(mesh.uvs.data()), mesh.uvs.size() * 2);
  }
}

void emit_object(Emitter& e, const Object& object, const Scene& scene, ArraySink& sink) {
  const Mesh& mesh = object_mesh(scene, object);
  e.open('{');
  e.field("name", object.name);
  if (object.materials.size() == 1 && mesh.material_indices.empty()) {
    e.key("material");
    e.string(scene.materials[object.materials[0]].name);
  } else {
    e.key("materials");
    e.raw("[");
    for (std::size_t k = 0; k < object.materials.size(); ++k) {
      if (k) e.raw(", ");
      e.string(scene.materials[object.materials[k]].name);
    }
    e.raw("]");
  }
  e.key("transform");
  e.matrix(object.world_from_object);
  if (object.instance_of) {
    e.field("instance_of", scene.meshes[*object.instance_of].name);
  } else {
    e.key("mesh");
    e.open('{');
    emit_mesh_arrays(e, mesh, sink);
    e.close('}');
  }
  e.close('}');
}

// The shared meshes (extension), only when there are any: a scene without
// instances is written exactly as format 1 without the extension reads it.
void emit_shared_meshes(Emitter& e, const Scene& scene, ArraySink& sink) {
  if (scene.meshes.empty()) return;
  e.key("meshes");
  e.open('[');
  for (const SharedMesh& shared : scene.meshes) {
    e.item();
    e.open('{');
    e.field("name", shared.name);
    emit_mesh_arrays(e, shared.mesh, sink);
    e.close('}');
  }
  e.close(']');
}

void emit_render(Emitter& e, const RenderSettings& r) {
  e.open('{');
  e.field("method", method_name(r.method));
  e.field("model", model_name(r.model));
  e.field("shading", shading_name(r.shading));
  e.field("local_viewer", r.local_viewer);
  e.field("two_sided", r.two_sided);
  e.field("samples", r.samples);
  e.field("max_depth", r.max_depth);
  e.field("threads", r.threads);
  e.field("area_samples", r.area_samples);
  e.field("normal_weighting", normal_weighting_name(r.normal_weighting));
  e.key("radiosity");
  e.open('{');
  e.field("max_patch_size", r.radiosity.max_patch_size);
  e.field("tolerance", r.radiosity.tolerance);
  e.field("max_iterations", r.radiosity.max_iterations);
  e.field("display", r.radiosity.display == RadiosityDisplay::gouraud ? "gouraud" : "two_pass");
  e.field("link_error", r.radiosity.link_error);
  e.field("max_levels", r.radiosity.max_levels);
  e.field("cluster_distance", r.radiosity.cluster_distance);
  e.field("visibility_rays", r.radiosity.visibility_rays);
  e.close('}');
  if (r.region) {
    e.key("region");
    e.open('{');
    e.field("x", r.region->x);
    e.field("y", r.region->y);
    e.field("width", r.region->width);
    e.field("height", r.region->height);
    e.close('}');
  }
  e.close('}');
}

std::string emit_scene(const Scene& scene, ArraySink& sink, const fs::path& folder) {
  std::string out;
  Emitter e(out);
  e.open('{');
  e.key("illum");
  e.integer(scene.version);
  e.key("camera");
  emit_camera(e, scene.camera);
  e.key("ambient");
  e.vec3(scene.ambient);
  e.key("background");
  e.vec3(scene.background);
  e.key("materials");
  e.open('[');
  for (const Material& m : scene.materials) {
    e.item();
    emit_material(e, m, folder);
  }
  e.close(']');
  e.key("lights");
  e.open('[');
  for (const Light& light : scene.lights) {
    e.item();
    emit_light(e, light);
  }
  e.close(']');
  emit_shared_meshes(e, scene, sink);
  e.key("objects");
  e.open('[');
  for (const Object& object : scene.objects) {
    e.item();
    emit_object(e, object, scene, sink);
  }
  e.close(']');
  e.key("render");
  emit_render(e, scene.render);
  e.close('}');
  out += '\n';
  return out;
}

}  // namespace

std::string scene_to_json(const Scene& scene) {
  // Only a valid scene is written: no NaN (which JSON cannot hold) and no
  // dangling material index.
  validate_scene(scene);
  ArraySink inline_arrays(nullptr, "");
  return emit_scene(scene, inline_arrays, fs::path("."));
}

void write_scene_file(const Scene& scene, const std::filesystem::path& path, const SceneWriteOptions& options) {
  validate_scene(scene);
  if (path.filename().empty())
    throw Error(Status::invalid_argument, path.string(), "names a folder, not a scene file");
  if (!options.binary_buffers) {
    ArraySink inline_arrays(nullptr, "");
    const std::string text = emit_scene(scene, inline_arrays, path.parent_path());
    AtomicFile json(path);
    json.write(text.data(), text.size());
    json.finish();
    json.commit();
    return;
  }
  const fs::path bin_path = fs::path(path).replace_extension(".bin");
  if (bin_path.filename() == path.filename())
    throw Error(Status::invalid_argument, path.string(),
                "the scene file would overwrite its own buffer file (give it another extension, e.g. .json)");
  // Both files are complete before either replaces anything, so an error
  // leaves the old pair as it was.
  AtomicFile bin(bin_path);
  ArraySink buffers(&bin, bin_path.filename().string());
  const std::string text = emit_scene(scene, buffers, path.parent_path());
  AtomicFile json(path);
  json.write(text.data(), text.size());
  bin.finish();
  json.finish();
  bin.commit();
  json.commit();
}

}  // namespace illum
