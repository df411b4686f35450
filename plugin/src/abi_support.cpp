#include "abi_support.h"

#include <climits>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <unordered_map>

namespace illum::abi {
namespace {

thread_local std::string last_error;

struct Registry {
  std::mutex mutex;
  std::unordered_map<std::uintptr_t, std::shared_ptr<IllumSceneObject>> live;
  std::uintptr_t next_id = 1;
};

Registry& registry() {
  static Registry* r = new Registry;  // never destroyed: handles may be released during exit
  return *r;
}

std::uintptr_t id_of(IllumScene handle) { return reinterpret_cast<std::uintptr_t>(handle); }

std::string handle_text(IllumScene handle) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%p", static_cast<void*>(handle));
  return buf;
}

}  // namespace

IllumStatus to_status(Status status) noexcept {
  switch (status) {
    case Status::ok: return ILLUM_STATUS_OK;
    case Status::invalid_argument: return ILLUM_STATUS_INVALID_ARGUMENT;
    case Status::parse_error: return ILLUM_STATUS_PARSE_ERROR;
    case Status::io_error: return ILLUM_STATUS_IO_ERROR;
    case Status::out_of_memory: return ILLUM_STATUS_OUT_OF_MEMORY;
    case Status::cancelled: return ILLUM_STATUS_CANCELLED;
    case Status::unsupported: return ILLUM_STATUS_UNSUPPORTED;
    case Status::internal: return ILLUM_STATUS_INTERNAL;
  }
  return ILLUM_STATUS_INTERNAL;
}

const char* last_error_text() noexcept { return last_error.c_str(); }

IllumStatus fail(const char* function, IllumStatus status, const char* message) noexcept {
  try {
    last_error.assign(function);
    last_error.append(": ");
    last_error.append(message);
  } catch (...) {
    // Not even the message fits in memory: keep what was written, if anything.
  }
  return status;
}

IllumScene register_scene(std::unique_ptr<IllumSceneObject> object) {
  std::shared_ptr<IllumSceneObject> shared(std::move(object));
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  const std::uintptr_t id = r.next_id++;
  r.live.emplace(id, std::move(shared));
  return reinterpret_cast<IllumScene>(id);
}

std::shared_ptr<IllumSceneObject> find_scene(IllumScene handle, const char* argument) {
  if (handle == nullptr) throw AbiError(ILLUM_STATUS_INVALID_HANDLE, std::string(argument) + ": is NULL");
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  auto it = r.live.find(id_of(handle));
  if (it == r.live.end())
    throw AbiError(ILLUM_STATUS_INVALID_HANDLE, std::string(argument) + ": " + handle_text(handle) +
                                                    " is not a live scene (released, or never created)");
  return it->second;
}

void unregister_scene(IllumScene handle) {
  if (handle == nullptr) throw AbiError(ILLUM_STATUS_INVALID_HANDLE, "scene: is NULL");
  std::shared_ptr<IllumSceneObject> doomed;  // destroyed after the lock is released
  Registry& r = registry();
  {
    std::lock_guard lock(r.mutex);
    auto it = r.live.find(id_of(handle));
    if (it == r.live.end())
      throw AbiError(ILLUM_STATUS_INVALID_HANDLE,
                     "scene: " + handle_text(handle) + " is not a live scene (released, or never created)");
    doomed = std::move(it->second);
    r.live.erase(it);
  }
}

void require_pointer(const void* pointer, const char* argument) {
  if (pointer == nullptr) throw Error(Status::invalid_argument, argument, "is NULL");
}

void check_struct_size(std::uint32_t struct_size, std::size_t minimum, const char* struct_name,
                       const char* argument, const char* init_function) {
  if (struct_size < minimum)
    throw Error(Status::invalid_argument, std::string(argument) + ".struct_size",
                std::to_string(struct_size) + " is smaller than sizeof(" + struct_name + ") = " +
                    std::to_string(minimum) + " (fill the struct with " + init_function + " first)");
}

glm::mat4 matrix_from_rows(const float* rows, const std::string& argument) {
  require_pointer(rows, argument.c_str());
  glm::mat4 m(1.0f);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      const float v = rows[r * 4 + c];
      if (!std::isfinite(v))
        throw Error(Status::invalid_argument, argument + "[" + std::to_string(r * 4 + c) + "]",
                    std::isnan(v) ? "is NaN" : "is infinite");
      m[c][r] = v;  // glm is column-major: m[column][row]
    }
  return m;
}

void rows_from_matrix(const glm::mat4& m, float* rows) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) rows[r * 4 + c] = m[c][r];
}

glm::vec3 vec3_from(const float* v) { return glm::vec3(v[0], v[1], v[2]); }

void store_vec3(const glm::vec3& v, float* out) {
  out[0] = v.x;
  out[1] = v.y;
  out[2] = v.z;
}

int checked_int(std::uint32_t value, const std::string& argument) {
  if (value > static_cast<std::uint32_t>(INT_MAX))
    throw Error(Status::invalid_argument, argument, std::to_string(value) + " is too large");
  return static_cast<int>(value);
}

}  // namespace illum::abi
