#include "core/image/pixel_allocator.h"

#include <array>
#include <mutex>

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

}  // namespace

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
  return ::operator new(bytes);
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
