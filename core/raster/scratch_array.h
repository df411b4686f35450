#pragma once
// A growable array of trivial values that is NOT initialized on allocation.
// The rasterizer's large per-frame buffers (the visibility buffer, screen
// vertices, tile bins) are fully written by parallel passes before they are
// read, so zero-filling them in std::vector::resize would be a long serial,
// uncancellable step (and would fault in every page on one thread). Capacity
// is kept when the size shrinks, so steady-state frames do not allocate.
#include <cstddef>
#include <memory>
#include <type_traits>

namespace illum {

template <class T>
class ScratchArray {
  static_assert(std::is_trivially_default_constructible_v<T> && std::is_trivially_destructible_v<T>);

 public:
  // Contents are indeterminate after a resize that grows the capacity.
  void resize(std::size_t n) {
    if (n > capacity_) {
      data_.reset();  // free first: the peak is one buffer, not two
      data_.reset(new T[n]);
      capacity_ = n;
    }
    size_ = n;
  }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

 private:
  std::unique_ptr<T[]> data_;
  std::size_t size_ = 0, capacity_ = 0;
};

}  // namespace illum
