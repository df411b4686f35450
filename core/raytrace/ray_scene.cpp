#include "core/raytrace/ray_scene.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include <sys/mman.h>

#include <embree3/rtcore.h>

#include "core/util/error.h"
#include "core/util/memory_limit.h"

namespace illum {

// The device with what its callbacks record. Heap-allocated so that the
// callbacks' user pointer survives moves of the RayScene.
struct RayScene::Device {
  RTCDevice device = nullptr;
  std::mutex mutex;
  std::string first_error;  // the first message Embree reported, with its code
  RTCError first_code = RTC_ERROR_NONE;
  std::atomic<std::int64_t> bytes{0};  // what Embree holds now
  // Build-time progress (only set while the constructor runs).
  Progress* progress = nullptr;
  std::thread::id owner;
  std::atomic<bool> cancelled{false};
  // The meshes' vertex and index buffers, shared with Embree (freed after
  // the device is released, so after every geometry that reads them).
  struct FreeBlock {
    void operator()(void* p) const noexcept { std::free(p); }
  };
  std::vector<std::unique_ptr<void, FreeBlock>> buffers;

  ~Device() {
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

const char* embree_error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "none";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "error";
}

void on_error(void* user, RTCError code, const char* message) {
  auto* d = static_cast<RayScene::Device*>(user);
  std::lock_guard lock(d->mutex);
  if (d->first_code != RTC_ERROR_NONE) return;
  d->first_code = code;
  d->first_error = std::string(embree_error_name(code)) + (message ? std::string(": ") + message : "");
}

// Embree's allocations count against the process's memory cap; refusing one
// makes the build fail with RTC_ERROR_OUT_OF_MEMORY, which becomes
// Status::out_of_memory below.
bool on_memory(void* user, ssize_t bytes, bool /*post*/) {
  auto* d = static_cast<RayScene::Device*>(user);
  const std::int64_t now = d->bytes.fetch_add(bytes, std::memory_order_relaxed) + bytes;
  if (bytes > 0 && static_cast<std::uint64_t>(std::max<std::int64_t>(now, 0)) > memory_limit_bytes()) {
    d->bytes.fetch_sub(bytes, std::memory_order_relaxed);
    return false;
  }
  return true;
}

// Runs on Embree's build threads. Progress::report may only be called from
// the thread that owns the operation, so other threads only poll for stop.
bool on_progress(void* user, double fraction) {
  auto* d = static_cast<RayScene::Device*>(user);
  if (d->progress == nullptr) return true;
  if (std::this_thread::get_id() == d->owner) d->progress->report(fraction);
  if (d->progress->should_stop()) {
    d->cancelled.store(true, std::memory_order_relaxed);
    return false;
  }
  return true;
}

}  // namespace

RayScene::RayScene(const SceneGeometry& geometry, Progress* progress)
    : device_(std::make_unique<Device>()), triangle_count_(geometry.triangles.size()) {
  // The destructor does not run for a constructor that throws.
  try {
    build(geometry, progress);
  } catch (...) {
    release_scenes();
    throw;
  }
}

void RayScene::release_scenes() {
  if (scene_) rtcReleaseScene(static_cast<RTCScene>(scene_));
  scene_ = nullptr;
  for (void* s : mesh_scenes_) rtcReleaseScene(static_cast<RTCScene>(s));
  mesh_scenes_.clear();
}

namespace {

const char* const kWhere = "ray tracing scene";

// Throws the first Embree error recorded on `d`, if any, saying which step
// failed.
void check_embree(RayScene::Device& d, const char* step) {
  const RTCError code = rtcGetDeviceError(d.device);
  std::lock_guard lock(d.mutex);
  if (d.first_code == RTC_ERROR_NONE && code == RTC_ERROR_NONE) return;
  const RTCError c = d.first_code != RTC_ERROR_NONE ? d.first_code : code;
  const std::string what = std::string("Embree failed to ") + step + ": " +
                           (d.first_error.empty() ? embree_error_name(c) : d.first_error);
  if (c == RTC_ERROR_CANCELLED || d.cancelled) throw Error(Status::cancelled, kWhere, "cancelled by the caller");
  if (c == RTC_ERROR_OUT_OF_MEMORY) throw Error(Status::out_of_memory, kWhere, what);
  if (c == RTC_ERROR_UNSUPPORTED_CPU) throw Error(Status::unsupported, kWhere, what);
  throw Error(Status::internal, kWhere, what);
}

// The device, reporting errors and allocations to `d`.
// At most AVX2 kernels: Embree 3.13.5's AVX-512 traversal never returns
// from some occlusion queries on instanced scenes (tests/scenes/
// raytrace_instances.json on an AMD EPYC with AVX-512: rtcOccluded16 in the
// Release build, rtcOccluded1M in the ASan build, both spinning for minutes
// inside Embree), and with max_isa=avx2 the same queries, 16-wide packets
// included, pass in 2.3 s. A hang there could not be cancelled, and inside
// Blender it would lose the artist's work.
void create_device(RayScene::Device& d) {
  d.device = rtcNewDevice("max_isa=avx2");
  if (!d.device) {
    const RTCError code = rtcGetDeviceError(nullptr);
    throw Error(Status::internal, kWhere, std::string("Embree device creation failed: ") + embree_error_name(code));
  }
  rtcSetDeviceErrorFunction(d.device, on_error, &d);
  rtcSetDeviceMemoryMonitorFunction(d.device, on_memory, &d);
}

// A block for a mesh buffer, `bytes` plus Embree's 16-byte read past the
// last element, kept by `d`. Faulting pages in, not copying, is what
// filling a big buffer costs here (perf -e page-faults of a 1M-triangle
// illum render: the copies into rtcSetNewGeometryBuffer's blocks took 15 %
// of the process's faults), so a block of 2 MiB or more is 2 MiB aligned,
// advised onto transparent huge pages (one fault instead of 512) and
// populated in one call, as the scene reader's buffers are; both are hints
// the kernel may decline. Smaller blocks (a shared mesh's) stay small.
void* mesh_block(RayScene::Device& d, std::size_t bytes) {
  constexpr std::size_t huge = std::size_t{2} << 20;
  const bool large = bytes + 16 >= huge;
  const std::size_t align = large ? huge : 16;
  const std::size_t size = (bytes + 16 + align - 1) / align * align;
  void* block = std::aligned_alloc(align, size);
  if (!block) throw Error(Status::out_of_memory, kWhere, "could not allocate the mesh buffers");
  d.buffers.emplace_back(block);
  if (large) {
    ::madvise(block, size, MADV_HUGEPAGE);
#ifdef MADV_POPULATE_WRITE
    ::madvise(block, size, MADV_POPULATE_WRITE);
#endif
  }
  return block;
}

// Copies positions (padded to 16 bytes) and triangles into the mesh's
// buffers, refusing triangles that refer past the vertices.
void fill_mesh_buffers(std::span<const glm::vec3> positions, std::span<const glm::uvec3> triangles, float* vertices,
                       std::uint32_t* indices) {
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const glm::vec3& p = positions[i];
    vertices[4 * i + 0] = p.x;
    vertices[4 * i + 1] = p.y;
    vertices[4 * i + 2] = p.z;
    vertices[4 * i + 3] = 0.0f;
  }
  const std::uint32_t vertex_count = static_cast<std::uint32_t>(positions.size());
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const glm::uvec3& t = triangles[i];
    if (t.x >= vertex_count || t.y >= vertex_count || t.z >= vertex_count)
      throw Error(Status::internal, kWhere, "triangle " + std::to_string(i) + " refers to a vertex past the end");
    indices[3 * i + 0] = t.x;
    indices[3 * i + 1] = t.y;
    indices[3 * i + 2] = t.z;
  }
}

// The triangles as geometry id 0 of `scene` (its only triangle mesh, so
// prim ids are triangle indices).
void attach_triangles(RayScene::Device& d, RTCScene scene, std::span<const glm::vec3> positions,
                      std::span<const glm::uvec3> triangles) {
  // Embree reads vertices with 16-byte loads: a stride of 16 keeps each
  // vertex aligned, and mesh_block pads the end.
  auto* vertices = static_cast<float*>(mesh_block(d, 4 * sizeof(float) * positions.size()));
  auto* indices = static_cast<std::uint32_t*>(mesh_block(d, 3 * sizeof(std::uint32_t) * triangles.size()));
  fill_mesh_buffers(positions, triangles, vertices, indices);
  RTCGeometry mesh = rtcNewGeometry(d.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  check_embree(d, "create the triangle mesh");
  rtcSetSharedGeometryBuffer(mesh, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vertices, 0, 4 * sizeof(float),
                             positions.size());
  rtcSetSharedGeometryBuffer(mesh, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices, 0,
                             3 * sizeof(std::uint32_t), triangles.size());
  rtcCommitGeometry(mesh);
  rtcAttachGeometryByID(scene, mesh, 0);
  rtcReleaseGeometry(mesh);
  check_embree(d, "set up the triangle mesh");
}

// A new scene with the flags every query relies on: robust (rays through
// shared edges and vertices never slip between two triangles), context
// filter functions (occluded(..., pass_through, ...) skips triangles
// without a filter on every other query).
RTCScene new_scene(RayScene::Device& d) {
  RTCScene scene = rtcNewScene(d.device);
  check_embree(d, "create the scene");
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
  return scene;
}

}  // namespace

void RayScene::build(const SceneGeometry& geometry, Progress* progress) {
  if (progress) progress->check_cancelled();
  if (geometry.positions.size() > 0xffffffffu || geometry.triangles.size() > 0xffffffffu)
    throw Error(Status::unsupported, kWhere, "more than 2^32 vertices or triangles");
  // Embree's BVH with its triangle copies needs roughly 100 bytes per
  // triangle on top of the 16-byte vertices and 12-byte indices copied below;
  // an instance only its transform and a node of the top-level BVH.
  std::size_t stored = geometry.triangles.size();
  for (const MeshGeometry& m : geometry.meshes) stored += m.triangles.size();
  check_memory(stored, 128, kWhere, "the Embree scene");
  check_memory(geometry.instances.size(), 256, kWhere, "the Embree instances");

  const glm::vec3 size = geometry.bounds_max - geometry.bounds_min;
  extent_ = std::max({size.x, size.y, size.z, 0.0f});
  if (!std::isfinite(extent_)) throw Error(Status::invalid_argument, kWhere, "scene bounds are not finite");

  Device& d = *device_;
  create_device(d);
  // At most 8 rays a packet: the device runs at most AVX2 kernels
  // (create_device says why), whose native width is 8.
  packet_width_ = rtcGetDeviceProperty(d.device, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED)   ? 8
                  : rtcGetDeviceProperty(d.device, RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED) ? 4
                                                                                              : 1;
  RTCScene scene = new_scene(d);
  scene_ = scene;
  if (!geometry.triangles.empty()) attach_triangles(d, scene, geometry.positions, geometry.triangles);
  attach_instances(geometry);

  d.progress = progress;
  d.owner = std::this_thread::get_id();
  rtcSetSceneProgressMonitorFunction(scene, on_progress, &d);
  rtcCommitScene(scene);
  rtcSetSceneProgressMonitorFunction(scene, nullptr, nullptr);
  d.progress = nullptr;
  check_embree(d, "build the BVH");
  if (progress) progress->check_cancelled();
}

// One Embree scene per shared mesh with instances (its own BVH, built
// once), and one instance geometry per instance, attached to the top-level
// scene with id 1 + its index (id 0 is the geometry's own triangles), so a
// hit's instID[0] - 1 is the instance. Embree applies world_from_object to
// the mesh (it intersects the ray transformed into object space).
void RayScene::attach_instances(const SceneGeometry& geometry) {
  if (geometry.instances.empty()) return;
  Device& d = *device_;
  auto ids = std::make_unique<InstanceMaterials>();
  ids->own_triangles = static_cast<std::uint32_t>(geometry.triangles.size());
  std::vector<RTCScene> by_mesh(geometry.meshes.size(), nullptr);
  for (std::size_t k = 0; k < geometry.meshes.size(); ++k) {
    const MeshGeometry& m = geometry.meshes[k];
    RTCScene s = new_scene(d);
    mesh_scenes_.push_back(s);
    if (!m.triangles.empty()) attach_triangles(d, s, m.positions, m.triangles);
    rtcCommitScene(s);
    check_embree(d, "build a shared mesh's BVH");
    by_mesh[k] = s;
    ids->slots.push_back(m.triangle_slot);
  }
  for (std::size_t i = 0; i < geometry.instances.size(); ++i) {
    const InstanceGeometry& instance = geometry.instances[i];
    RTCGeometry g = rtcNewGeometry(d.device, RTC_GEOMETRY_TYPE_INSTANCE);
    check_embree(d, "create an instance");
    rtcSetGeometryInstancedScene(g, by_mesh[instance.mesh]);
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, &instance.placement.world_from_object[0][0]);
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(static_cast<RTCScene>(scene_), g, static_cast<unsigned>(i + 1));
    rtcReleaseGeometry(g);
    check_embree(d, "set up an instance");
    ids->first.push_back(static_cast<std::uint32_t>(ids->materials.size()));
    ids->mesh.push_back(instance.mesh);
    ids->materials.insert(ids->materials.end(), instance.materials.begin(), instance.materials.end());
  }
  instance_materials_ = std::move(ids);
}

std::vector<std::uint8_t> RayScene::pass_through_table(const SceneGeometry& geometry,
                                                       std::span<const std::uint8_t> by_material) {
  std::vector<std::uint8_t> table(geometry.triangles.size() + (geometry.has_instances() ? by_material.size() : 0));
  for (std::size_t t = 0; t < geometry.triangles.size(); ++t) table[t] = by_material[geometry.triangle_material[t]];
  if (geometry.has_instances())
    std::copy(by_material.begin(), by_material.end(), table.begin() + static_cast<std::ptrdiff_t>(geometry.triangles.size()));
  return table;
}

RayScene::~RayScene() { release_scenes(); }

RayScene::RayScene(RayScene&& other) noexcept
    : device_(std::move(other.device_)),
      scene_(std::exchange(other.scene_, nullptr)),
      mesh_scenes_(std::move(other.mesh_scenes_)),
      instance_materials_(std::move(other.instance_materials_)),
      triangle_count_(other.triangle_count_),
      extent_(other.extent_),
      packet_width_(other.packet_width_) {}

RayScene& RayScene::operator=(RayScene&& other) noexcept {
  if (this != &other) {
    release_scenes();
    scene_ = std::exchange(other.scene_, nullptr);
    mesh_scenes_ = std::move(other.mesh_scenes_);
    instance_materials_ = std::move(other.instance_materials_);
    device_ = std::move(other.device_);
    triangle_count_ = other.triangle_count_;
    extent_ = other.extent_;
    packet_width_ = other.packet_width_;
  }
  return *this;
}

namespace {

inline void set_ray(RTCRay& r, const glm::vec3& o, const glm::vec3& d, float t_min, float t_max) {
  r.org_x = o.x;
  r.org_y = o.y;
  r.org_z = o.z;
  r.tnear = t_min;
  r.dir_x = d.x;
  r.dir_y = d.y;
  r.dir_z = d.z;
  r.time = 0.0f;
  r.tfar = t_max;
  r.mask = 0xffffffffu;
  r.id = 0;
  r.flags = 0;
}

inline RayScene::Hit to_hit(const RTCRayHit& rh) {
  RayScene::Hit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  h.t = rh.ray.tfar;
  h.triangle = rh.hit.primID;
  h.u = rh.hit.u;
  h.v = rh.hit.v;
  if (rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID) h.instance = rh.hit.instID[0] - 1;
  return h;
}

}  // namespace

RayScene::Hit RayScene::intersect(const Ray& ray, float t_min, float t_max) const {
  if (!scene_) return {};
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  set_ray(rh.ray, ray.origin, ray.direction, t_min, t_max);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(static_cast<RTCScene>(scene_), &context, &rh);
  return to_hit(rh);
}

bool RayScene::occluded(const glm::vec3& origin, const glm::vec3& direction, float t_max) const {
  if (!scene_) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay r;
  set_ray(r, origin, direction, 0.0f, t_max);
  rtcOccluded1(static_cast<RTCScene>(scene_), &context, &r);
  // Embree marks an occluded ray by setting tfar to -infinity.
  return r.tfar < 0.0f;
}

namespace {

// An intersect context carrying the pass-through table: Embree hands the
// context pointer to the filter, and `base` is the first member. With
// `crossed_by_id` set, the filter flags crossings per ray (indexed by the
// ray's id) instead of in `crossed`.
struct PassThroughContext {
  RTCIntersectContext base;
  const RayScene::InstanceMaterials* ids;  // null without instances
  const std::uint8_t* pass_through;
  std::size_t count;
  bool crossed;
  std::uint8_t* crossed_by_id;
};

void pass_through_filter(const RTCFilterFunctionNArguments* args) {
  auto* context = reinterpret_cast<PassThroughContext*>(const_cast<RTCIntersectContext*>(args->context));
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    unsigned prim = RTCHitN_primID(args->hit, args->N, i);
    if (context->ids) {
      const unsigned inst = RTCHitN_instID(args->hit, args->N, i, 0);
      prim = context->ids->id(inst == RTC_INVALID_GEOMETRY_ID ? SceneGeometry::kNoInstance : inst - 1, prim);
    }
    if (prim < context->count && context->pass_through[prim] != 0) {
      args->valid[i] = 0;  // reject: the query goes on past this triangle
      if (context->crossed_by_id)
        context->crossed_by_id[RTCRayN_id(args->ray, args->N, i)] = 1;
      else
        context->crossed = true;
    }
  }
}

// A stream of `count` rays traced in chunks, so the staging stays on the
// stack: fill(i, ray) sets ray i into its slot, trace(begin, n, staging)
// queries one chunk, read(i, ray) takes ray i's answer.
template <class R, class Fill, class Trace, class Read>
void for_each_chunk(std::size_t count, Fill fill, Trace trace, Read read) {
  constexpr std::size_t kChunk = 256;
  alignas(64) R staging[kChunk];
  for (std::size_t begin = 0; begin < count; begin += kChunk) {
    const std::size_t n = std::min(kChunk, count - begin);
    for (std::size_t i = 0; i < n; ++i) fill(begin + i, staging[i]);
    trace(begin, n, staging);
    for (std::size_t i = 0; i < n; ++i) read(begin + i, staging[i]);
  }
}

// The context of many occlusion queries at once: `pass_through` triangles
// (none when empty) are skipped, crossings flagged by ray id once
// crossed_by_id is set.
PassThroughContext stream_context(const RayScene::InstanceMaterials* ids, std::span<const std::uint8_t> pass_through,
                                  bool coherent) {
  PassThroughContext context;
  rtcInitIntersectContext(&context.base);
  context.ids = ids;
  context.base.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  if (!pass_through.empty()) context.base.filter = pass_through_filter;
  context.pass_through = pass_through.data();
  context.count = pass_through.size();
  context.crossed = false;
  context.crossed_by_id = nullptr;
  return context;
}

}  // namespace

bool RayScene::occluded(const glm::vec3& origin, const glm::vec3& direction, float t_max,
                        std::span<const std::uint8_t> pass_through, bool& crossed) const {
  if (!scene_) return false;
  PassThroughContext context = stream_context(instance_materials_.get(), pass_through, false);
  RTCRay r;
  set_ray(r, origin, direction, 0.0f, t_max);
  rtcOccluded1(static_cast<RTCScene>(scene_), &context.base, &r);
  if (context.crossed) crossed = true;
  return r.tfar < 0.0f;
}

void RayScene::occluded(std::span<const Segment> segments, std::span<std::uint8_t> blocked,
                        std::span<const std::uint8_t> pass_through, std::span<std::uint8_t> crossed,
                        bool coherent) const {
  const bool filtered = !pass_through.empty();
  if (blocked.size() < segments.size() || (filtered && crossed.size() < segments.size()))
    throw Error(Status::internal, "RayScene::occluded", "fewer result slots than segments");
  if (!scene_) {
    std::fill_n(blocked.begin(), segments.size(), std::uint8_t{0});
    if (filtered) std::fill_n(crossed.begin(), segments.size(), std::uint8_t{0});
    return;
  }
  PassThroughContext context = stream_context(instance_materials_.get(), pass_through, coherent);
  for_each_chunk<RTCRay>(
      segments.size(),
      [&](std::size_t i, RTCRay& r) {
        set_ray(r, segments[i].origin, segments[i].direction, 0.0f, segments[i].t_max);
      },
      [&](std::size_t begin, std::size_t n, RTCRay* staging) {
        for (std::size_t i = 0; i < n; ++i) staging[i].id = static_cast<unsigned>(i);
        context.crossed_by_id = filtered ? crossed.data() + begin : nullptr;
        if (filtered) std::fill_n(crossed.begin() + static_cast<std::ptrdiff_t>(begin), n, std::uint8_t{0});
        rtcOccluded1M(static_cast<RTCScene>(scene_), &context.base, staging, static_cast<unsigned>(n), sizeof(RTCRay));
      },
      // Embree marks an occluded ray by setting tfar to -infinity.
      [&](std::size_t i, const RTCRay& r) { blocked[i] = r.tfar < 0.0f ? 1 : 0; });
}

void RayScene::intersect(std::span<const Ray> rays, std::span<Hit> hits, float t_min, float t_max,
                         bool coherent) const {
  if (hits.size() < rays.size())
    throw Error(Status::internal, "RayScene::intersect", "fewer hit slots than rays");
  if (!scene_) {
    std::fill(hits.begin(), hits.begin() + static_cast<std::ptrdiff_t>(rays.size()), Hit{});
    return;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  for_each_chunk<RTCRayHit>(
      rays.size(),
      [&](std::size_t i, RTCRayHit& rh) {
        set_ray(rh.ray, rays[i].origin, rays[i].direction, t_min, t_max);
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      },
      [&](std::size_t, std::size_t n, RTCRayHit* staging) {
        rtcIntersect1M(static_cast<RTCScene>(scene_), &context, staging, static_cast<unsigned>(n), sizeof(RTCRayHit));
      },
      [&](std::size_t i, const RTCRayHit& rh) { hits[i] = to_hit(rh); });
}

namespace {

// Embree's packet types and calls of one width.
template <int K, class RayHitK, class RayK, void (*Intersect)(const int*, RTCScene, RTCIntersectContext*, RayHitK*),
          void (*Occluded)(const int*, RTCScene, RTCIntersectContext*, RayK*)>
struct Packet {
  static constexpr int width = K;
  using RayHit = RayHitK;
  using Ray = RayK;
  static void intersect(const int* v, RTCScene s, RTCIntersectContext* c, RayHit* r) { Intersect(v, s, c, r); }
  static void occluded(const int* v, RTCScene s, RTCIntersectContext* c, Ray* r) { Occluded(v, s, c, r); }
};
using Packet8 = Packet<8, RTCRayHit8, RTCRay8, rtcIntersect8, rtcOccluded8>;
using Packet4 = Packet<4, RTCRayHit4, RTCRay4, rtcIntersect4, rtcOccluded4>;

// Lane k of a packet: what set_ray does for one RTCRay.
template <class R>
inline void set_lane(R& r, int k, const glm::vec3& o, const glm::vec3& d, float t_max, unsigned id) {
  r.org_x[k] = o.x;
  r.org_y[k] = o.y;
  r.org_z[k] = o.z;
  r.tnear[k] = 0.0f;
  r.dir_x[k] = d.x;
  r.dir_y[k] = d.y;
  r.dir_z[k] = d.z;
  r.time[k] = 0.0f;
  r.tfar[k] = t_max;
  r.mask[k] = 0xffffffffu;
  r.id[k] = id;
  r.flags[k] = 0;
}

// The packets of `order`, K rays each (the last one padded with invalid
// lanes): fill(i, packet, lane) sets ray i into a lane, query traces the
// packet with its valid mask, read(i, packet, lane) takes ray i's answer.
template <int K, class P, class Fill, class Query, class Read>
void for_each_packet(std::span<const std::uint32_t> order, Fill fill, Query query, Read read) {
  alignas(64) P packet{};
  alignas(64) int valid[K];
  for (std::size_t begin = 0; begin < order.size(); begin += K) {
    const int n = static_cast<int>(std::min<std::size_t>(K, order.size() - begin));
    for (int k = 0; k < K; ++k) valid[k] = k < n ? -1 : 0;
    for (int k = 0; k < n; ++k) fill(order[begin + k], packet, k);
    query(valid, packet);
    for (int k = 0; k < n; ++k) read(order[begin + k], packet, k);
  }
}

template <class Calls, class RayAt>
void intersect_k(RTCScene scene, RTCIntersectContext* context, std::span<const std::uint32_t> order, RayAt ray_at,
                 std::span<RayScene::Hit> hits) {
  using P = typename Calls::RayHit;
  for_each_packet<Calls::width, P>(
      order,
      [&](std::uint32_t i, P& p, int k) {
        const RayScene::Segment s = ray_at(i);
        set_lane(p.ray, k, s.origin, s.direction, s.t_max, i);
        p.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        p.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
        p.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      },
      [&](const int* valid, P& p) { Calls::intersect(valid, scene, context, &p); },
      [&](std::uint32_t i, const P& p, int k) {
        RayScene::Hit h;
        if (p.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID) {
          h.t = p.ray.tfar[k];
          h.triangle = p.hit.primID[k];
          h.u = p.hit.u[k];
          h.v = p.hit.v[k];
          if (p.hit.instID[0][k] != RTC_INVALID_GEOMETRY_ID) h.instance = p.hit.instID[0][k] - 1;
        }
        hits[i] = h;
      });
}

template <class Calls>
void occluded_k(RTCScene scene, RTCIntersectContext* context, std::span<const std::uint32_t> order,
                std::span<const RayScene::Segment> segments, std::span<std::uint8_t> blocked) {
  using P = typename Calls::Ray;
  for_each_packet<Calls::width, P>(
      order,
      [&](std::uint32_t i, P& p, int k) {
        set_lane(p, k, segments[i].origin, segments[i].direction, segments[i].t_max, i);
      },
      [&](const int* valid, P& p) { Calls::occluded(valid, scene, context, &p); },
      // Embree marks an occluded lane by setting its tfar to -infinity.
      [&](std::uint32_t i, const P& p, int k) { blocked[i] = p.tfar[k] < 0.0f ? 1 : 0; });
}

// The packet width's instance of a query (width 1: one ray at a time).
template <class Query>
void at_width(int width, Query query) {
  switch (width) {
    case 8: query(std::type_identity<Packet8>{}); return;
    default: query(std::type_identity<Packet4>{}); return;
  }
}

}  // namespace

void RayScene::intersect_packets(std::span<const Ray> rays, std::span<const std::uint32_t> order,
                                 std::span<Hit> hits, bool coherent) const {
  if (hits.size() < rays.size() || order.size() > rays.size())
    throw Error(Status::internal, "RayScene::intersect_packets", "more rays ordered or fewer hit slots than rays");
  if (!scene_ || packet_width_ == 1) {
    for (std::uint32_t i : order) hits[i] = intersect(rays[i]);
    return;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  const auto ray_at = [&](std::uint32_t i) {
    return Segment{rays[i].origin, rays[i].direction, std::numeric_limits<float>::infinity()};
  };
  at_width(packet_width_, [&](auto k) {
    intersect_k<typename decltype(k)::type>(static_cast<RTCScene>(scene_), &context, order, ray_at, hits);
  });
}

void RayScene::intersect_packets(std::span<const Segment> segments, std::span<const std::uint32_t> order,
                                 std::span<Hit> hits, bool coherent) const {
  if (hits.size() < segments.size() || order.size() > segments.size())
    throw Error(Status::internal, "RayScene::intersect_packets", "more segments ordered or fewer hit slots than segments");
  if (!scene_ || packet_width_ == 1) {
    for (std::uint32_t i : order) hits[i] = intersect({segments[i].origin, segments[i].direction}, 0.0f, segments[i].t_max);
    return;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  const auto ray_at = [&](std::uint32_t i) { return segments[i]; };
  at_width(packet_width_, [&](auto k) {
    intersect_k<typename decltype(k)::type>(static_cast<RTCScene>(scene_), &context, order, ray_at, hits);
  });
}

void RayScene::occluded_packets(std::span<const Segment> segments, std::span<const std::uint32_t> order,
                                std::span<std::uint8_t> blocked, std::span<const std::uint8_t> pass_through,
                                std::span<std::uint8_t> crossed, bool coherent) const {
  const bool filtered = !pass_through.empty();
  if (blocked.size() < segments.size() || (filtered && crossed.size() < segments.size()) ||
      order.size() > segments.size())
    throw Error(Status::internal, "RayScene::occluded_packets", "more segments ordered or fewer result slots than segments");
  if (!scene_ || packet_width_ == 1) {
    for (std::uint32_t i : order) {
      bool c = false;
      const Segment& s = segments[i];
      blocked[i] = (filtered ? occluded(s.origin, s.direction, s.t_max, pass_through, c)
                             : occluded(s.origin, s.direction, s.t_max)) ? 1 : 0;
      if (filtered) crossed[i] = c ? 1 : 0;
    }
    return;
  }
  PassThroughContext context = stream_context(instance_materials_.get(), pass_through, coherent);
  // The filter flags crossings by ray id, which is the segment's index.
  context.crossed_by_id = filtered ? crossed.data() : nullptr;
  if (filtered)
    for (std::uint32_t i : order) crossed[i] = 0;
  at_width(packet_width_, [&](auto k) {
    occluded_k<typename decltype(k)::type>(static_cast<RTCScene>(scene_), &context.base, order, segments, blocked);
  });
}

float RayScene::offset_distance(const glm::vec3& p) const {
  const float magnitude = std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
  return kOffsetScale * (magnitude + extent_);
}

glm::vec3 RayScene::offset_ray_origin(const glm::vec3& p, const glm::vec3& geometric_normal,
                                      Side side) const {
  const float d = offset_distance(p);
  return side == Side::front ? p + d * geometric_normal : p - d * geometric_normal;
}

}  // namespace illum
