#include "core/image/pixel_allocator.h"

#include <array>
#include <cstdint>
#include <mutex>

#include <sys/mman.h>

namespace illum {
namespace {

constexpr std::size_t min_kept_bytes = std::size_t{1} << 20;

struct KeptBlock {
  void* block = nullptr;
  std::size_t bytes = 0;
};

// The two most recently freed large blocks, newest first.
struct BlockCache {
  std::mutex mutex;
  std::array<KeptBlock, 2> kept;
};

// Never destroyed, so an Image freed during static destruction still finds
// it; what it holds is returned to the system at exit.
BlockCache& cache() {
  static BlockCache* c = new BlockCache;
  return *c;
}

constexpr std::size_t huge_page_bytes = std::size_t{2} << 20;

}  // namespace

void advise_huge_pages(void* block, std::size_t bytes) noexcept {
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(block) + huge_page_bytes - 1) & ~(huge_page_bytes - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(block) + bytes) & ~(huge_page_bytes - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

void* allocate_pixel_block(std::size_t bytes) {
  if (bytes >= min_kept_bytes) {
    BlockCache& c = cache();
    std::lock_guard lock(c.mutex);
    for (KeptBlock& k : c.kept) {
      if (k.block != nullptr && k.bytes == bytes) {
        void* block = k.block;
        k = {};
        return block;
      }
    }
  }
  void* block = ::operator new(bytes);
  if (bytes >= huge_page_bytes) advise_huge_pages(block, bytes);
  return block;
}

void free_pixel_block(void* block, std::size_t bytes) noexcept {
  if (block == nullptr) return;
  if (bytes >= min_kept_bytes) {
    BlockCache& c = cache();
    std::lock_guard lock(c.mutex);
    // The oldest goes back to the system; the newest is kept first.
    ::operator delete(c.kept[1].block);
    c.kept[1] = c.kept[0];
    c.kept[0] = {block, bytes};
    return;
  }
  ::operator delete(block);
}

}  // namespace illum
