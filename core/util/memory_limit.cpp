#include "core/util/memory_limit.h"

#include <atomic>
#include <cstdlib>
#include <cstdio>
#include <limits>

#include "core/util/error.h"

namespace illum {
namespace {

constexpr std::uint64_t default_limit = 8ull << 30;

std::uint64_t initial_limit() {
  if (const char* env = std::getenv("ILLUM_MEMORY_LIMIT_MB")) {
    char* end = nullptr;
    const unsigned long long mb = std::strtoull(env, &end, 10);
    if (end != env && *end == '\0' && mb > 0 && mb < (1ull << 43)) return mb << 20;
  }
  return default_limit;
}

std::atomic<std::uint64_t>& limit() {
  static std::atomic<std::uint64_t> value{initial_limit()};
  return value;
}

std::string format_bytes(long double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (bytes >= 1024.0L && u < 6) {
    bytes /= 1024.0L;
    ++u;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1Lf %s", bytes, units[u]);
  return buf;
}

}  // namespace

std::uint64_t memory_limit_bytes() { return limit().load(); }

void set_memory_limit_bytes(std::uint64_t bytes) {
  if (bytes == 0) throw Error(Status::invalid_argument, "memory limit", "must be greater than 0");
  limit().store(bytes);
}

void check_memory(std::uint64_t count, std::uint64_t element_size, const std::string& where,
                  const std::string& what) {
  const long double bytes = static_cast<long double>(count) * static_cast<long double>(element_size);
  const std::uint64_t cap = memory_limit_bytes();
  if (bytes > static_cast<long double>(cap)) {
    throw Error(Status::out_of_memory, where,
                what + " would need " + format_bytes(bytes) + ", over the memory limit of " +
                    format_bytes(static_cast<long double>(cap)) +
                    " (raise it with --memory-limit, ILLUM_MEMORY_LIMIT_MB or illum_set_memory_limit)");
  }
}

}  // namespace illum
