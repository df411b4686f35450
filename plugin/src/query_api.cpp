// Library-wide queries and settings: version, last error, memory cap.
#include "abi_support.h"
#include "core/util/memory_limit.h"

using illum::abi::guarded;

extern "C" {

ILLUM_API uint32_t illum_get_version(void) { return static_cast<uint32_t>(ILLUM_VERSION); }

ILLUM_API const char* illum_get_last_error(void) { return illum::abi::last_error_text(); }

ILLUM_API IllumStatus illum_set_memory_limit(uint64_t bytes) {
  return guarded("illum_set_memory_limit", [&] {
    if (bytes == 0) throw illum::Error(illum::Status::invalid_argument, "bytes", "must be greater than 0");
    illum::set_memory_limit_bytes(bytes);
  });
}

ILLUM_API IllumStatus illum_get_memory_limit(uint64_t* bytes) {
  return guarded("illum_get_memory_limit", [&] {
    illum::abi::require_pointer(bytes, "bytes");
    *bytes = illum::memory_limit_bytes();
  });
}

}  // extern "C"
