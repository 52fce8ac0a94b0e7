// AlignedBuffer<T>: an owning, 64-byte aligned array of trivially copyable T that is not
// initialised on allocation (large image and volume buffers are always written before read,
// and zeroing 64 MiB costs as much as blending it).
//
// Large blocks (≥ 1 MiB) come from a small cache of freed blocks when one fits: compositing
// allocates and frees image buffers of tens of MiB every frame, and fresh blocks come from the
// kernel as new pages that it must map and zero — measured at about 40 % of a 2048² frame
// before the cache (BENCHMARKS.md). The cache holds at most kCachedBlocks blocks.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <span>
#include <type_traits>

namespace scrim {

namespace detail {
// A block of at least `bytes` (64-byte aligned); `capacity` receives its real size. `pixels`:
// it holds image pixels, which the timing-only simulation may share between ranks.
void* acquire_block(std::size_t bytes, std::size_t& capacity, bool pixels = false);
// Returns a block to the cache, or to the system when the cache is full.
void release_block(void* block, std::size_t capacity) noexcept;
// Frees every cached block (for memory measurements).
void drop_cached_blocks() noexcept;
}  // namespace detail

template <typename T>
class AlignedBuffer {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  static constexpr std::size_t kAlignment = 64;

  AlignedBuffer() = default;
  explicit AlignedBuffer(std::size_t n) : AlignedBuffer(n, false) {}
  // Pixels: values that only images hold (see sim::timing_only); anything else must not say so.
  struct Pixels {};
  AlignedBuffer(std::size_t n, Pixels) : AlignedBuffer(n, true) {}
  // A view of `n` values that something else owns and keeps alive (another rank's segment of a
  // shared window): never freed by this buffer. A copy of it owns its values.
  static AlignedBuffer borrowed(T* values, std::size_t n) {
    AlignedBuffer b;
    b.data_ = std::unique_ptr<T, Free>(values, Free{0, true, true});
    b.size_ = n;
    return b;
  }
  AlignedBuffer(const AlignedBuffer& o) : AlignedBuffer(o.size_, o.data_.get_deleter().pixels) {
    if (size_) std::memcpy(data_.get(), o.data_.get(), size_ * sizeof(T));
  }
  AlignedBuffer& operator=(const AlignedBuffer& o) {
    if (this != &o) *this = AlignedBuffer(o);
    return *this;
  }
  AlignedBuffer(AlignedBuffer&& o) noexcept : data_(std::move(o.data_)), size_(o.size_) { o.size_ = 0; }
  AlignedBuffer& operator=(AlignedBuffer&& o) noexcept {
    data_ = std::move(o.data_);
    size_ = o.size_;
    o.size_ = 0;
    return *this;
  }

  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  std::size_t size() const { return size_; }
  T& operator[](std::size_t i) { return data_.get()[i]; }
  const T& operator[](std::size_t i) const { return data_.get()[i]; }
  std::span<T> span() { return {data(), size_}; }
  std::span<const T> span() const { return {data(), size_}; }
  void fill(const T& v) { std::fill(data(), data() + size_, v); }

 private:
  AlignedBuffer(std::size_t n, bool pixels) : size_(n) {
    if (n == 0) return;
    std::size_t capacity = 0;
    void* p = detail::acquire_block(n * sizeof(T), capacity, pixels);
    data_ = std::unique_ptr<T, Free>(static_cast<T*>(p), Free{capacity, pixels});
  }
  struct Free {
    std::size_t capacity = 0;
    bool pixels = false;
    bool borrowed = false;
    void operator()(T* p) const {
      if (!borrowed) detail::release_block(p, capacity);
    }
  };
  std::unique_ptr<T, Free> data_;
  std::size_t size_ = 0;
};

}  // namespace scrim
