#pragma once
// Reading, validating and writing scene files (format version 1, documented in
// tests/scenes/README.md). Every error is an Error whose message starts with
// the JSON path of the offending value, e.g.
//   "objects[3].mesh.triangles[17]: vertex index 912 is out of range (the mesh has 900 vertices)".
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "core/scene/scene.h"
#include "core/util/error.h"

namespace illum {

// Checks a scene built in code (C ABI, exporter, tests) against every rule the
// reader enforces: ranges, finiteness, index bounds, unique names. Messages use
// the same JSON paths a file would have.
void validate_scene(const Scene& scene);

// A scene that has passed validate_scene and has not changed since: only
// its constructor (which validates) makes one, and it gives the scene out
// read-only or whole. A Session adopts it without checking it again, so a
// scene read from a file is validated once, by the reader (issue 16).
class ValidScene {
 public:
  // Validates `scene`; its errors carry `status` (the reader's parse_error,
  // invalid_argument for a scene built in code).
  explicit ValidScene(Scene scene, Status status = Status::invalid_argument);

  const Scene& scene() const { return scene_; }
  // The scene itself, for a caller that changes it (and so no longer holds
  // a ValidScene): `Scene s = read_scene_file(path);`.
  operator Scene() && { return std::move(scene_); }

 private:
  Scene scene_;
};

// Reads a scene file. Buffers are resolved against the file's folder; a buffer
// uri that is absolute or leaves that folder is an error. Status::parse_error
// for malformed content (any rule of validate_scene included: the reader
// checks the structure, keys and types, then runs validate_scene once),
// io_error for unreadable files, out_of_memory when the declared sizes
// exceed the memory cap.
ValidScene read_scene_file(const std::filesystem::path& path);

// Parses scene JSON text. `base_dir` is where buffer uris are resolved (and
// confined to); `source_name` prefixes messages ("scene.json").
ValidScene parse_scene(std::string_view json_text, const std::filesystem::path& base_dir,
                       const std::string& source_name = "scene");

// What validate_scene checks of objects[index] (its material indices into
// `materials`, transform and mesh), with the same messages: an edit of one
// object is checked without walking the others. For an instance the shared
// mesh is not at hand: its index is checked when the geometry is built.
void validate_object(const Object& object, std::size_t index, const std::vector<Material>& materials);
// The same with the scene's shared meshes at hand: an instance's mesh index,
// slots and uvs are checked too.
void validate_object(const Object& object, std::size_t index, const std::vector<Material>& materials,
                     const std::vector<SharedMesh>& meshes);
// What validate_scene checks of a shared mesh that would be meshes[index]
// after `meshes` (its arrays, a unique non-empty name).
void validate_shared_mesh(const SharedMesh& mesh, std::size_t index, const std::vector<SharedMesh>& meshes);

// A copy of the scene without its objects: what an edit of anything but the
// meshes needs validated, without copying or walking every triangle.
Scene scene_without_objects(const Scene& scene);

struct SceneWriteOptions {
  // false: arrays inline in the JSON. true: arrays in one binary file beside
  // the JSON (`<stem>.bin`), referenced as buffers.
  bool binary_buffers = false;
};

// Writes a scene file (atomically, like images). Values are written with
// enough digits that reading the file back gives the same floats.
void write_scene_file(const Scene& scene, const std::filesystem::path& path,
                      const SceneWriteOptions& options = {});

// The JSON text of a scene with inline arrays; texture files are written
// relative to the working directory.
std::string scene_to_json(const Scene& scene);

struct SceneSummary {
  std::size_t objects = 0, materials = 0, lights = 0;
  std::size_t vertices = 0, triangles = 0;  // in the picture: each instance counts its mesh's
  std::size_t instances = 0, shared_meshes = 0;  // extension: objects with instance_of, Scene::meshes
  std::size_t stored_triangles = 0;              // in the scene: each shared mesh counted once
  glm::vec3 bounds_min{0.0f}, bounds_max{0.0f};  // world space
};
SceneSummary summarize_scene(const Scene& scene);
std::string format_summary(const SceneSummary& summary);

// The enumerations' names as the scene file spells them, turned back into
// values (method_name() and friends in scene.h go the other way); nullopt
// for any other text. For the command line's --method/--model/--shading.
std::optional<Method> method_from_name(std::string_view name);
std::optional<Model> model_from_name(std::string_view name);
std::optional<Shading> shading_from_name(std::string_view name);
std::optional<NormalWeighting> normal_weighting_from_name(std::string_view name);
const char* normal_weighting_name(NormalWeighting w);  // "equal", "area", "angle"

// A camera-to-world matrix made rigid, as the reader does with a file's
// `camera.matrix` (Blender's camera matrices may carry scale): the view axis
// (local -Z) is kept, +Y is made orthogonal to it (Gram-Schmidt), +X
// completes a right-handed frame, translation is kept; scale, shear and a
// mirror are dropped. A matrix that is already rigid to float precision
// (columns orthonormal within 1e-6) is returned unchanged, so writing a scene
// and reading it back gives the same matrix bit for bit. Throws
// Error(status, "camera.matrix", ...) when the last row is not [0, 0, 0, 1]
// or the rotation part is singular.
glm::mat4 rigid_camera_matrix(const glm::mat4& world_from_camera,
                              Status status = Status::invalid_argument);

}  // namespace illum
