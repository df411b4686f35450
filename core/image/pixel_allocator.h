#pragma once
// The allocator of Image::pixels. Two things make an interactive re-shade
// cheaper than a plain std::vector<glm::vec4>:
//  - construct() without a value default-initializes, so resize leaves the
//    pixels unwritten for renderers that write every pixel in a parallel
//    pass (zero-filling 1280 x 720 first is a serial pass over 14 MiB);
//  - large blocks are recycled: the last two freed blocks of 1 MiB or more
//    are kept and handed out again for a request of the same size. Every
//    viewport frame allocates a new image; from the system allocator that
//    memory arrives as fresh pages, faulted in and zeroed by the kernel
//    (about 1.2 ms for 14 MiB here), which a kept block skips. At most two
//    image blocks stay allocated after the last image is freed.
#include <cstddef>
#include <new>
#include <utility>

namespace illum {

// Advises the whole 2 MiB pages of a block not yet touched onto transparent
// huge pages: its first writes then fault once per 2 MiB instead of once per
// 4 KiB page. A fresh 1920 x 1080 image faults 8,100 times otherwise, 29 %
// of a 1M-triangle ray-traced `illum render`'s page faults (perf -e
// page-faults), each several microseconds on this kind of VM. A hint the
// kernel may decline (as the scene reader's buffers are advised).
void advise_huge_pages(void* block, std::size_t bytes) noexcept;

// Fresh blocks of 2 MiB or more are advised onto huge pages.
// Thread-safe; the bytes passed to free must be those allocated.
void* allocate_pixel_block(std::size_t bytes);
void free_pixel_block(void* block, std::size_t bytes) noexcept;

template <class T>
struct PixelAllocator {
  using value_type = T;

  PixelAllocator() = default;
  template <class U>
  PixelAllocator(const PixelAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(allocate_pixel_block(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept { free_pixel_block(p, n * sizeof(T)); }

  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }

  template <class U>
  bool operator==(const PixelAllocator<U>&) const noexcept {
    return true;
  }
};

}  // namespace illum
