#pragma once
// What every C ABI entry point shares: the one exception-catching wrapper, the
// thread-local last error, the registry of live scene handles, struct_size
// checks and the row-major matrix conversions. Internal to libillum.so.
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <new>
#include <stdexcept>
#include <string>

#include <glm/glm.hpp>

#include "core/render/session.h"
#include "core/util/error.h"
#include "illum/illum.h"

// The object behind an IllumScene handle (illum.h declares it incomplete).
// The mutex serializes calls on one scene and is held for a whole render, so
// a render never sees half an edit. An edit from another thread first
// interrupts the render (Session::PendingEdit), then takes the mutex; a
// render about to start waits on `edited` for the edits announced so far.
struct IllumSceneObject {
  std::mutex mutex;
  std::condition_variable edited;
  illum::Session session;
};

namespace illum::abi {

// An error that only the C ABI has a status for (ILLUM_STATUS_INVALID_HANDLE)
// or that must keep an exact ABI status.
class AbiError : public std::runtime_error {
 public:
  AbiError(IllumStatus status, const std::string& what) : std::runtime_error(what), status_(status) {}
  IllumStatus status() const noexcept { return status_; }

 private:
  IllumStatus status_;
};

IllumStatus to_status(Status status) noexcept;

// Records `message` as this thread's last error, prefixed by the entry point's
// name ("illum_add_mesh: desc.triangles[17]: ..."), and returns `status`.
IllumStatus fail(const char* function, IllumStatus status, const char* message) noexcept;
// This thread's last error ("" if none yet).
const char* last_error_text() noexcept;

// Runs one entry point's body: every exception becomes a status and a
// message; nothing crosses the C boundary.
template <class Body>
IllumStatus guarded(const char* function, Body&& body) noexcept {
  try {
    body();
    return ILLUM_STATUS_OK;
  } catch (const AbiError& e) {
    return fail(function, e.status(), e.what());
  } catch (const Error& e) {
    return fail(function, to_status(e.status()), e.what());
  } catch (const std::bad_alloc&) {
    return fail(function, ILLUM_STATUS_OUT_OF_MEMORY, "out of memory: an allocation failed");
  } catch (const std::exception& e) {
    return fail(function, ILLUM_STATUS_INTERNAL, e.what());
  } catch (...) {
    return fail(function, ILLUM_STATUS_INTERNAL, "an unknown exception was thrown");
  }
}

// Live scenes. A handle is an id, never an address, so a released or made-up
// handle is looked up and rejected, never dereferenced, and is never reused
// for a later scene.
IllumScene register_scene(std::unique_ptr<IllumSceneObject> object);
// The scene behind `handle`, kept alive for the caller even if another thread
// releases it meanwhile. Throws AbiError(INVALID_HANDLE) naming `argument`.
std::shared_ptr<IllumSceneObject> find_scene(IllumScene handle, const char* argument = "scene");
// Throws AbiError(INVALID_HANDLE) if the handle is not live.
void unregister_scene(IllumScene handle);

// The live scene behind a handle, locked for the duration of one call. A call
// on a scene from inside that scene's own progress callback (same thread,
// render under way) fails with INVALID_ARGUMENT instead of deadlocking.
// Access::edit interrupts a render of the scene in flight on another thread
// instead of waiting for it to finish; Access::read (queries) waits for it;
// Access::render also lets the edits announced meanwhile go first, so that a
// render and an edit never take turns failing each other.
class SceneLock {
 public:
  enum class Access { read, edit, render };
  explicit SceneLock(IllumScene handle, Access access = Access::read);
  ~SceneLock();
  SceneLock(const SceneLock&) = delete;
  SceneLock& operator=(const SceneLock&) = delete;

  Session& session() { return object_->session; }
  // Marks the scene as rendering on this thread until the lock is released.
  void mark_rendering();

 private:
  std::shared_ptr<IllumSceneObject> object_;
  std::unique_lock<std::mutex> lock_;
  Access access_;
  bool rendering_ = false;
  const IllumSceneObject* previous_rendering_ = nullptr;
};

// Throws Error(invalid_argument) for a null pointer argument.
void require_pointer(const void* pointer, const char* argument);

// Description structs: `minimum` is the size of the struct in the version
// that introduced it (fields are only ever appended), so a newer caller's
// larger struct is accepted and a smaller one is rejected naming the struct.
void check_struct_size(std::uint32_t struct_size, std::size_t minimum, const char* struct_name,
                       const char* argument, const char* init_function);

template <class T>
void check_desc(const T* desc, const char* struct_name, const char* argument, const char* init_function) {
  require_pointer(desc, argument);
  check_struct_size(desc->struct_size, sizeof(T), struct_name, argument, init_function);
}

// illum.h's matrices: 16 floats, row-major, acting on column vectors. Every
// element must be finite (`argument` names the array in messages).
glm::mat4 matrix_from_rows(const float* rows, const std::string& argument);
void rows_from_matrix(const glm::mat4& m, float* rows);

glm::vec3 vec3_from(const float* v);
void store_vec3(const glm::vec3& v, float* out);

// A uint32 from the C side that the core keeps as int.
int checked_int(std::uint32_t value, const std::string& argument);

}  // namespace illum::abi
