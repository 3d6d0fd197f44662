// Caching allocators: nothing in a training loop's steady state should reach the system allocator.
//
// - Tensor storage (cached_alloc / cached_free): freed blocks are kept in per-size free lists and
//   handed out again for the same size, so a loop that asks for the same shapes every step neither
//   calls the system allocator nor page-faults on fresh memory.
// - Small objects (pool_alloc / pool_free, PoolAllocator): the bookkeeping the autograd creates for
//   every op — each tensor's TensorImpl with its shared_ptr control block, each graph Node — comes
//   from per-size-class free lists of fixed-size blocks. A step creates and frees the same number of
//   them, so after the first step every request is a free-list pop.
//
// Both are thread-safe (tensors may be created and freed on any thread) and hold at most the peak
// number of blocks that were ever live at once; release_cached_memory() hands the free ones back.
#pragma once
#include <cstddef>
#include <cstring>
#include <new>
#include <type_traits>

namespace choreo {

void* cached_alloc(std::size_t bytes);  // 64-byte aligned; never returns nullptr (throws bad_alloc)
void cached_free(void* p, std::size_t bytes);

// Blocks of up to kPoolMaxBytes, aligned for any fundamental type. Larger requests go straight to
// the system allocator (nothing in the engine makes them).
constexpr std::size_t kPoolMaxBytes = 1024;
void* pool_alloc(std::size_t bytes);  // never returns nullptr (throws bad_alloc)
void pool_free(void* p, std::size_t bytes) noexcept;

// A standard allocator over pool_alloc, for std::allocate_shared (which rebinds it to the type that
// holds the object and its reference counts, so both live in one pooled block).
template <class T>
struct PoolAllocator {
  using value_type = T;
  static_assert(alignof(T) <= alignof(std::max_align_t), "PoolAllocator: over-aligned type");
  PoolAllocator() = default;
  template <class U>
  PoolAllocator(const PoolAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(pool_alloc(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) noexcept { pool_free(p, n * sizeof(T)); }
  template <class U>
  bool operator==(const PoolAllocator<U>&) const noexcept { return true; }
  template <class U>
  bool operator!=(const PoolAllocator<U>&) const noexcept { return false; }
};

// A fixed-size array copy of plain values (ids that embedding / nll_loss keep for their backward)
// with storage from the tensor cache, so a loop that copies the same number every step allocates
// nothing. Move-only, so it can sit in a backward closure without ever being duplicated.
template <class T>
class CachedArray {
  static_assert(std::is_trivially_copyable<T>::value, "CachedArray holds plain values");

 public:
  CachedArray(const T* src, std::size_t n) : n_(n) {
    if (n_) {
      p_ = static_cast<T*>(cached_alloc(n_ * sizeof(T)));
      std::memcpy(p_, src, n_ * sizeof(T));
    }
  }
  ~CachedArray() { cached_free(p_, n_ * sizeof(T)); }
  CachedArray(CachedArray&& o) noexcept : p_(o.p_), n_(o.n_) {
    o.p_ = nullptr;
    o.n_ = 0;
  }
  CachedArray(const CachedArray&) = delete;
  CachedArray& operator=(const CachedArray&) = delete;
  CachedArray& operator=(CachedArray&&) = delete;
  std::size_t size() const { return n_; }
  const T& operator[](std::size_t i) const { return p_[i]; }

 private:
  T* p_ = nullptr;
  std::size_t n_ = 0;
};

struct AllocStats {
  long system_allocs = 0;  // tensor-storage blocks obtained from the system (cache misses)
  long cache_hits = 0;     // tensor-storage blocks reused from the cache
  std::size_t bytes_cached = 0;
  std::size_t bytes_in_use = 0;
  long pool_system_allocs = 0;  // small-object blocks obtained from the system (pool misses)
  long pool_hits = 0;           // small-object blocks reused from a free list
};
AllocStats alloc_stats();
void release_cached_memory();  // returns every free cached block (storage and small objects) to the system

}  // namespace choreo
