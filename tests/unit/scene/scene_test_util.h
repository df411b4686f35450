#pragma once
// Helpers shared by the scene tests: a minimal valid scene as JSON, temporary
// folders, raw binary files, and an exact comparison of two scenes.
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/scene/scene.h"
#include "core/scene/scene_io.h"
#include "core/util/error.h"

namespace illum::scene_test {

using nlohmann::json;

// The smallest scene the format accepts, plus one triangle.
inline json minimal_scene() {
  return json::parse(R"({
    "illum": 1,
    "camera": {"position": [0, 0, 5], "look_at": [0, 0, 0], "up": [0, 1, 0]},
    "materials": [{"name": "red", "kd": [1, 0, 0]}],
    "objects": [{"name": "tri", "material": "red",
                 "mesh": {"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0], "triangles": [0, 1, 2]}}]
  })");
}

// JSON text of `j`; the string "@INF@" anywhere becomes the number 1e999,
// which no JSON library can hold as a value but a file can contain (it reads
// as infinity).
inline std::string text_of(const json& j) {
  std::string text = j.dump(2);
  const std::string marker = "\"@INF@\"";
  for (std::size_t at; (at = text.find(marker)) != std::string::npos;) text.replace(at, marker.size(), "1e999");
  return text;
}

// A fresh, empty folder under the system's temporary folder, removed at the
// end of the test.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("illum_scene_" + std::string(info ? info->name() : "x") + "_" + std::to_string(::getpid()) + "_" +
             std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Appends little-endian 4-byte values (this test runs on little-endian hosts;
// the reader's byte order handling is for others).
template <class T>
void append_values(std::vector<unsigned char>& bytes, const std::vector<T>& values) {
  static_assert(sizeof(T) == 4);
  const std::size_t at = bytes.size();
  bytes.resize(at + values.size() * 4);
  if (!values.empty()) std::memcpy(bytes.data() + at, values.data(), values.size() * 4);
}

inline void write_bytes(const std::filesystem::path& path, const std::vector<unsigned char>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// Runs `f`, expecting an illum::Error; returns it (a copy) for inspection.
template <class F>
Error expect_error(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "expected an illum::Error, nothing was thrown";
  return Error(Status::ok, "nothing thrown");
}

inline bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <class V>
bool same_bits(const std::vector<V>& a, const std::vector<V>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(V)) == 0);
}

inline bool same_bits(const glm::vec3& a, const glm::vec3& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z);
}

inline bool same_bits(const glm::mat4& a, const glm::mat4& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

inline bool same_bits(const std::optional<Rgb>& a, const std::optional<Rgb>& b) {
  return a.has_value() == b.has_value() && (!a || same_bits(*a, *b));
}

// Every field of two scenes, float for float (bit patterns, so -0 and 0
// differ).
inline void expect_same_scene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.version, b.version);
  const Camera &ca = a.camera, &cb = b.camera;
  EXPECT_EQ(ca.projection, cb.projection);
  EXPECT_TRUE(same_bits(ca.world_from_camera, cb.world_from_camera));
  EXPECT_TRUE(same_bits(ca.fov_y, cb.fov_y));
  EXPECT_TRUE(same_bits(ca.ortho_height, cb.ortho_height));
  EXPECT_EQ(ca.width, cb.width);
  EXPECT_EQ(ca.height, cb.height);
  EXPECT_TRUE(same_bits(ca.near, cb.near));
  EXPECT_TRUE(same_bits(ca.far, cb.far));
  EXPECT_TRUE(same_bits(a.ambient, b.ambient));
  EXPECT_TRUE(same_bits(a.background, b.background));
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (std::size_t i = 0; i < a.materials.size(); ++i) {
    SCOPED_TRACE("materials[" + std::to_string(i) + "]");
    const Material &x = a.materials[i], &y = b.materials[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_TRUE(same_bits(x.kd, y.kd));
    EXPECT_TRUE(same_bits(x.ks, y.ks));
    EXPECT_TRUE(same_bits(x.n, y.n));
    EXPECT_TRUE(same_bits(x.ka, y.ka));
    EXPECT_TRUE(same_bits(x.emission, y.emission));
    EXPECT_TRUE(same_bits(x.reflect, y.reflect));
    EXPECT_TRUE(same_bits(x.transmit, y.transmit));
    EXPECT_TRUE(same_bits(x.ior, y.ior));
    EXPECT_TRUE(same_bits(x.tint, y.tint));
    EXPECT_EQ(x.fresnel, y.fresnel);
    EXPECT_EQ(x.kd_texture, y.kd_texture);
    EXPECT_EQ(x.ks_texture, y.ks_texture);
    EXPECT_EQ(x.n_texture, y.n_texture);
    EXPECT_EQ(x.emission_texture, y.emission_texture);
  }
  ASSERT_EQ(a.lights.size(), b.lights.size());
  for (std::size_t i = 0; i < a.lights.size(); ++i) {
    SCOPED_TRACE("lights[" + std::to_string(i) + "]");
    const Light &x = a.lights[i], &y = b.lights[i];
    ASSERT_EQ(x.kind.index(), y.kind.index());
    if (const auto* p = std::get_if<PointLight>(&x.kind)) {
      EXPECT_TRUE(same_bits(p->position, std::get<PointLight>(y.kind).position));
    } else if (const auto* d = std::get_if<DirectionalLight>(&x.kind)) {
      EXPECT_TRUE(same_bits(d->direction, std::get<DirectionalLight>(y.kind).direction));
    } else {
      const auto &s = std::get<SpotLight>(x.kind), &t = std::get<SpotLight>(y.kind);
      EXPECT_TRUE(same_bits(s.position, t.position));
      EXPECT_TRUE(same_bits(s.direction, t.direction));
      EXPECT_TRUE(same_bits(s.cutoff, t.cutoff));
      EXPECT_TRUE(same_bits(s.exponent, t.exponent));
    }
    EXPECT_TRUE(same_bits(x.color, y.color));
    EXPECT_TRUE(same_bits(x.ambient, y.ambient));
    EXPECT_TRUE(same_bits(x.diffuse, y.diffuse));
    EXPECT_TRUE(same_bits(x.specular, y.specular));
    EXPECT_TRUE(same_bits(x.attenuation, y.attenuation));
    EXPECT_EQ(x.falloff, y.falloff);
    EXPECT_EQ(x.eye_space, y.eye_space);
  }
  const auto same_mesh = [](const Mesh& x, const Mesh& y) {
    EXPECT_TRUE(same_bits(x.positions, y.positions));
    EXPECT_TRUE(same_bits(x.triangles, y.triangles));
    EXPECT_TRUE(same_bits(x.normals, y.normals));
    EXPECT_EQ(x.material_indices, y.material_indices);
    EXPECT_TRUE(same_bits(x.uvs, y.uvs));
  };
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    SCOPED_TRACE("objects[" + std::to_string(i) + "]");
    const Object &x = a.objects[i], &y = b.objects[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.materials, y.materials);
    EXPECT_TRUE(same_bits(x.world_from_object, y.world_from_object));
    EXPECT_EQ(x.instance_of, y.instance_of);
    same_mesh(x.mesh, y.mesh);
  }
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (std::size_t i = 0; i < a.meshes.size(); ++i) {
    SCOPED_TRACE("meshes[" + std::to_string(i) + "]");
    EXPECT_EQ(a.meshes[i].name, b.meshes[i].name);
    same_mesh(a.meshes[i].mesh, b.meshes[i].mesh);
  }
  const RenderSettings &ra = a.render, &rb = b.render;
  EXPECT_EQ(ra.method, rb.method);
  EXPECT_EQ(ra.model, rb.model);
  EXPECT_EQ(ra.shading, rb.shading);
  EXPECT_EQ(ra.local_viewer, rb.local_viewer);
  EXPECT_EQ(ra.two_sided, rb.two_sided);
  EXPECT_EQ(ra.samples, rb.samples);
  EXPECT_EQ(ra.max_depth, rb.max_depth);
  EXPECT_EQ(ra.threads, rb.threads);
  EXPECT_EQ(ra.normal_weighting, rb.normal_weighting);
  EXPECT_TRUE(same_bits(ra.radiosity.max_patch_size, rb.radiosity.max_patch_size));
  EXPECT_TRUE(same_bits(ra.radiosity.tolerance, rb.radiosity.tolerance));
  EXPECT_EQ(ra.radiosity.max_iterations, rb.radiosity.max_iterations);
  EXPECT_TRUE(same_bits(ra.radiosity.link_error, rb.radiosity.link_error));
  EXPECT_EQ(ra.radiosity.max_levels, rb.radiosity.max_levels);
  EXPECT_TRUE(same_bits(ra.radiosity.cluster_distance, rb.radiosity.cluster_distance));
  EXPECT_EQ(ra.radiosity.visibility_rays, rb.radiosity.visibility_rays);
}

}  // namespace illum::scene_test
