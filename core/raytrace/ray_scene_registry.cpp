#include "core/raytrace/ray_scene_registry.h"

#include <cstdint>
#include <cstring>
#include <mutex>
#include <vector>

namespace illum {

namespace {

// 64-bit hash of the words of a buffer (a multiply-rotate mix; collisions
// between two geometries of the same vertex and triangle counts are
// vanishingly unlikely, and the counts are compared as well).
std::uint64_t hash_bytes(std::uint64_t h, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  auto mix = [&](std::uint64_t word) {
    h ^= word;
    h *= 0x9e3779b97f4a7c15ull;
    h ^= h >> 29;
  };
  std::size_t i = 0;
  for (; i + 8 <= bytes; i += 8) {
    std::uint64_t word;
    std::memcpy(&word, p + i, 8);
    mix(word);
  }
  std::uint64_t tail = 0;
  if (bytes > i) std::memcpy(&tail, p + i, bytes - i);
  mix(tail ^ (static_cast<std::uint64_t>(bytes) << 56));
  return h;
}

struct RegistryEntry {
  std::uint64_t hash;
  std::size_t vertices, triangles, instances;
  std::weak_ptr<const RayScene> scene;
};

std::mutex registry_mutex;
std::vector<RegistryEntry> registry;

}  // namespace

std::shared_ptr<const RayScene> shared_ray_scene(const SceneGeometry& geometry, Progress* progress) {
  std::uint64_t h = 0x243f6a8885a308d3ull;
  h = hash_bytes(h, geometry.positions.data(), geometry.positions.size() * sizeof(glm::vec3));
  h = hash_bytes(h, geometry.triangles.data(), geometry.triangles.size() * sizeof(glm::uvec3));
  h = hash_bytes(h, &geometry.bounds_min, sizeof(glm::vec3));
  h = hash_bytes(h, &geometry.bounds_max, sizeof(glm::vec3));
  // Instances: each shared mesh and where each instance puts it (the flat
  // arrays above do not hold them).
  for (const MeshGeometry& m : geometry.meshes) {
    h = hash_bytes(h, m.positions.data(), m.positions.size() * sizeof(glm::vec3));
    h = hash_bytes(h, m.triangles.data(), m.triangles.size() * sizeof(glm::uvec3));
  }
  for (const InstanceGeometry& i : geometry.instances) {
    h = hash_bytes(h, &i.mesh, sizeof i.mesh);
    h = hash_bytes(h, &i.placement.world_from_object, sizeof i.placement.world_from_object);
  }
  const std::size_t instances = geometry.instances.size();

  std::lock_guard lock(registry_mutex);
  std::erase_if(registry, [](const RegistryEntry& e) { return e.scene.expired(); });
  for (const RegistryEntry& e : registry) {
    if (e.hash != h || e.vertices != geometry.positions.size() || e.triangles != geometry.triangles.size() ||
        e.instances != instances)
      continue;
    if (auto scene = e.scene.lock()) return scene;
  }
  auto scene = std::make_shared<const RayScene>(geometry, progress);
  registry.push_back({h, geometry.positions.size(), geometry.triangles.size(), instances, scene});
  return scene;
}

}  // namespace illum
