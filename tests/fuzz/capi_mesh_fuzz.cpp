// Fuzzes scene construction through the C ABI: the bytes become a camera, a
// material and a mesh (counts, positions that may be NaN or huge, indices that
// may be out of range, material slots), added with illum_add_mesh and, when
// accepted, rendered at 16x12. Every call must return a status: a crash,
// abort or escaping exception is a bug.
#include <cstdint>
#include <cstring>
#include <vector>

#include "illum/illum.h"

namespace {

struct Reader {
  const std::uint8_t* data;
  std::size_t size, pos = 0;
  template <class T>
  T take() {
    T v{};
    if (pos + sizeof(T) <= size) {
      std::memcpy(&v, data + pos, sizeof(T));
      pos += sizeof(T);
    } else {
      pos = size;
    }
    return v;
  }
  std::size_t left() const { return size - pos; }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader in{data, size};
  IllumScene scene = nullptr;
  if (illum_new_scene(&scene) != ILLUM_STATUS_OK) return 0;

  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  camera.width = 16;
  camera.height = 12;
  camera.world_from_camera[11] = 3.0f;  // at z = 3 looking down -Z
  camera.fov_y = 20.0f + static_cast<float>(in.take<std::uint8_t>());
  illum_set_camera(scene, &camera);

  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "m";
  material.kd[0] = in.take<float>();  // may be out of [0,1] or NaN: must be refused cleanly
  material.n = in.take<float>();
  std::uint32_t material_index = 0;
  if (illum_add_material(scene, &material, &material_index) != ILLUM_STATUS_OK) {
    material.kd[0] = 0.5f;
    material.n = 4.0f;
    illum_add_material(scene, &material, &material_index);
  }

  const std::uint32_t vertex_count = in.take<std::uint8_t>();
  const std::uint32_t triangle_count = in.take<std::uint8_t>();
  const bool with_normals = (in.take<std::uint8_t>() & 1) != 0;
  std::vector<float> positions(3 * vertex_count), normals(3 * vertex_count);
  std::vector<std::uint32_t> triangles(3 * triangle_count), slots(triangle_count);
  for (float& p : positions) p = in.take<float>();
  for (float& n : normals) n = in.take<float>();
  for (std::uint32_t& t : triangles) t = in.take<std::uint8_t>();
  for (std::uint32_t& s : slots) s = in.take<std::uint8_t>() % 2;

  IllumMeshDesc mesh;
  illum_init_mesh_desc(&mesh);
  mesh.name = "fuzzed";
  mesh.positions = positions.data();
  mesh.vertex_count = vertex_count;
  mesh.triangles = triangles.data();
  mesh.triangle_count = triangle_count;
  mesh.normals = with_normals ? normals.data() : nullptr;
  mesh.materials = &material_index;
  mesh.material_count = 1;
  mesh.material_indices = (in.take<std::uint8_t>() & 1) ? slots.data() : nullptr;
  if (illum_add_mesh(scene, &mesh, nullptr) == ILLUM_STATUS_OK) {
    std::vector<float> rgba(16 * 12 * 4);
    IllumRenderOptions options;
    illum_init_render_options(&options);
    options.threads = 1;
    illum_render_image(scene, &options, rgba.data(), rgba.size());
  }
  illum_release_scene(scene);
  return 0;
}
