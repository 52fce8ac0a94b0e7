#include "scrim/base/aligned_buffer.hpp"

#include <array>
#include <cstdlib>
#include <mutex>
#include <new>

#include "scrim/base/simulation.hpp"

namespace scrim::detail {

namespace {

constexpr std::size_t kAlignment = 64;
constexpr std::size_t kLarge = std::size_t{1} << 20;
constexpr int kCachedBlocks = 16;

struct Cache {
  std::mutex mutex;
  std::array<void*, kCachedBlocks> blocks{};
  std::array<std::size_t, kCachedBlocks> capacity{};
};

Cache& cache() {
  static Cache* c = new Cache;  // never destroyed: blocks may be released during static teardown
  return *c;
}

}  // namespace

// Blocks from SMPI's shared allocation (timing-only simulation) carry this bit in their
// capacity (real capacities are multiples of 64).
constexpr std::size_t kShared = 1;

// Pixel blocks from this size on are shared in the timing-only simulation: SMPI then skips
// copying messages between them (a private receive buffer would be written for real).
constexpr std::size_t kShareable = 4096;

void* acquire_block(std::size_t bytes, std::size_t& capacity, bool pixels) {
  bytes = (bytes + kAlignment - 1) / kAlignment * kAlignment;
  if (pixels && sim::timing_only() && bytes >= kShareable) {
    void* block = sim::allocate_shared(bytes);  // bytes: now the block's capacity
    capacity = bytes | kShared;
    return block;
  }
  if (bytes >= kLarge) {
    Cache& c = cache();
    std::lock_guard<std::mutex> lock(c.mutex);
    // The smallest cached block that fits without wasting more than its half.
    int best = -1;
    for (int i = 0; i < kCachedBlocks; ++i)
      if (c.blocks[static_cast<std::size_t>(i)] && c.capacity[static_cast<std::size_t>(i)] >= bytes &&
          c.capacity[static_cast<std::size_t>(i)] <= 2 * bytes &&
          (best < 0 || c.capacity[static_cast<std::size_t>(i)] < c.capacity[static_cast<std::size_t>(best)]))
        best = i;
    if (best >= 0) {
      void* p = c.blocks[static_cast<std::size_t>(best)];
      capacity = c.capacity[static_cast<std::size_t>(best)];
      c.blocks[static_cast<std::size_t>(best)] = nullptr;
      return p;
    }
  }
  void* p = std::aligned_alloc(kAlignment, bytes);
  if (!p) throw std::bad_alloc();
  capacity = bytes;
  return p;
}

void release_block(void* block, std::size_t capacity) noexcept {
  if (!block) return;
  if (capacity & kShared) {
    sim::free_shared(block, capacity & ~kShared);
    return;
  }
  if (capacity >= kLarge) {
    Cache& c = cache();
    std::lock_guard<std::mutex> lock(c.mutex);
    for (int i = 0; i < kCachedBlocks; ++i)
      if (!c.blocks[static_cast<std::size_t>(i)]) {
        c.blocks[static_cast<std::size_t>(i)] = block;
        c.capacity[static_cast<std::size_t>(i)] = capacity;
        return;
      }
    // Full: replace the smallest cached block, which is the least useful to keep.
    int smallest = 0;
    for (int i = 1; i < kCachedBlocks; ++i)
      if (c.capacity[static_cast<std::size_t>(i)] < c.capacity[static_cast<std::size_t>(smallest)]) smallest = i;
    if (c.capacity[static_cast<std::size_t>(smallest)] < capacity) {
      std::free(c.blocks[static_cast<std::size_t>(smallest)]);
      c.blocks[static_cast<std::size_t>(smallest)] = block;
      c.capacity[static_cast<std::size_t>(smallest)] = capacity;
      return;
    }
  }
  std::free(block);
}

void drop_cached_blocks() noexcept {
  Cache& c = cache();
  std::lock_guard<std::mutex> lock(c.mutex);
  for (void*& b : c.blocks) {
    std::free(b);
    b = nullptr;
  }
}

}  // namespace scrim::detail
