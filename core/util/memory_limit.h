#pragma once
// The memory cap: every large allocation (images, G-buffers, geometry,
// radiosity elements and links) is checked against it first, so an oversized
// request fails with Status::out_of_memory and a message instead of being
// killed by the kernel. Process-wide; default 8 GiB, or ILLUM_MEMORY_LIMIT_MB
// from the environment; the CLI's --memory-limit and the C ABI's
// illum_set_memory_limit change it.
#include <cstdint>
#include <string>

namespace illum {

std::uint64_t memory_limit_bytes();
void set_memory_limit_bytes(std::uint64_t bytes);

// Throws Error(Status::out_of_memory, where, ...) when `bytes` exceeds the
// cap. `count * element_size` is computed without overflow.
void check_memory(std::uint64_t count, std::uint64_t element_size, const std::string& where,
                  const std::string& what);

}  // namespace illum
