#pragma once
// Reading, validating and writing scene files (format version 1, documented in
// tests/scenes/README.md). Every error is an Error whose message starts with
// the JSON path of the offending value, e.g.
//   "objects[3].mesh.triangles[17]: vertex index 912 is out of range (the mesh has 900 vertices)".
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "core/scene/scene.h"

namespace illum {

// Reads a scene file. Buffers are resolved against the file's folder; a buffer
// uri that is absolute or leaves that folder is an error. Status::parse_error
// for malformed content, io_error for unreadable files, out_of_memory when the
// declared sizes exceed the memory cap.
Scene read_scene_file(const std::filesystem::path& path);

// Parses scene JSON text. `base_dir` is where buffer uris are resolved (and
// confined to); `source_name` prefixes messages ("scene.json").
Scene parse_scene(std::string_view json_text, const std::filesystem::path& base_dir,
                  const std::string& source_name = "scene");

// Checks a scene built in code (C ABI, exporter, tests) against every rule the
// reader enforces: ranges, finiteness, index bounds, unique names. Messages use
// the same JSON paths a file would have.
void validate_scene(const Scene& scene);

struct SceneWriteOptions {
  // false: arrays inline in the JSON. true: arrays in one binary file beside
  // the JSON (`<stem>.bin`), referenced as buffers.
  bool binary_buffers = false;
};

// Writes a scene file (atomically, like images). Values are written with
// enough digits that reading the file back gives the same floats.
void write_scene_file(const Scene& scene, const std::filesystem::path& path,
                      const SceneWriteOptions& options = {});

// The JSON text of a scene with inline arrays.
std::string scene_to_json(const Scene& scene);

struct SceneSummary {
  std::size_t objects = 0, materials = 0, lights = 0;
  std::size_t vertices = 0, triangles = 0;
  glm::vec3 bounds_min{0.0f}, bounds_max{0.0f};  // world space
};
SceneSummary summarize_scene(const Scene& scene);
std::string format_summary(const SceneSummary& summary);

}  // namespace illum
