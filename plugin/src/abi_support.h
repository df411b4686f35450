#pragma once
// What every C ABI entry point shares: the one exception-catching wrapper, the
// thread-local last error, the registry of live scene handles, struct_size
// checks and the row-major matrix conversions. Internal to libillum.so.
// Locking, validation and the interruption of a render by an edit are the
// Session's (core/render/session.h): the ABI only looks handles up.
#include <cstdint>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>

#include <glm/glm.hpp>

#include "core/render/session.h"
#include "core/util/error.h"
#include "illum/illum.h"

// The object behind an IllumScene handle (illum.h declares it incomplete).
struct IllumSceneObject {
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

// Throws Error(invalid_argument) for a null pointer argument.
void require_pointer(const void* pointer, const char* argument);

// Description structs: `minimum` is the size of the struct in the version
// that introduced it (fields are only ever appended), so a newer caller's
// larger struct is accepted and a smaller one is rejected naming the struct.
void check_struct_size(std::uint32_t struct_size, std::size_t minimum, const char* struct_name,
                       const char* argument, const char* init_function);

// What every illum_init_* does first: a zeroed struct that knows its size.
// False (nothing written) for NULL.
template <class T>
bool start_desc(T* desc) {
  if (!desc) return false;
  *desc = T{};
  desc->struct_size = sizeof(T);
  return true;
}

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
