// Caching allocators: see alloc.h for why.
#include "core/alloc.h"

#include <array>
#include <cstdlib>
#include <map>
#include <mutex>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace choreo {
namespace {

// Large tensor blocks are 2 MiB-aligned, whole 2 MiB pages, and advised as transparent huge pages
// (this system's THP mode is "madvise": without the advice every block is 4 KiB pages). A 30 MB
// activation then costs 15 page faults instead of 7 500 when first touched, and streaming through
// it one TLB entry per 2 MiB instead of per 4 KiB. Smaller blocks keep 64-byte alignment.
constexpr std::size_t kHugePage = std::size_t(2) << 20;
constexpr std::size_t kHugeMin = std::size_t(4) << 20;  // at most half a page of rounding on top

void* system_alloc(std::size_t n) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (n >= kHugeMin) {
    const std::size_t m = (n + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, m);
    if (p) madvise(p, m, MADV_HUGEPAGE);  // advice only: if refused, the block is ordinary memory
    return p;
  }
#endif
  return std::aligned_alloc(64, n);
}

struct Cache {
  std::mutex mu;
  std::map<std::size_t, std::vector<void*>> free_blocks;  // rounded size -> blocks
  AllocStats stats;
};

Cache& cache() {
  static Cache* c = new Cache();  // never destroyed: tensors may be freed during static teardown
  return *c;
}

std::size_t rounded(std::size_t bytes) { return (bytes + 63) / 64 * 64; }

// ---- small-object pool ----
// One free list per 16-byte size class. A free block stores the next pointer in its own first bytes
// (an intrusive list), so pushing and popping never allocates.
constexpr std::size_t kPoolGrain = 16;
constexpr std::size_t kPoolClasses = kPoolMaxBytes / kPoolGrain;
static_assert(kPoolGrain % alignof(std::max_align_t) == 0, "size classes keep malloc's alignment");

struct FreeBlock {
  FreeBlock* next;
};
struct PoolClass {
  std::mutex mu;
  FreeBlock* head = nullptr;
  long system_allocs = 0, hits = 0;
};
struct Pool {
  std::array<PoolClass, kPoolClasses> classes;
};
Pool& pool() {
  static Pool* p = new Pool();  // never destroyed, like the tensor cache
  return *p;
}
std::size_t pool_class(std::size_t bytes) { return (bytes == 0 ? 0 : (bytes - 1) / kPoolGrain); }

// Under AddressSanitizer the pool is bypassed: a recycled block would hide a use-after-free of a
// tensor handle or node from the sanitizer.
#if defined(__SANITIZE_ADDRESS__)  // GCC
constexpr bool kPoolBypass = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)  // Clang
constexpr bool kPoolBypass = true;
#else
constexpr bool kPoolBypass = false;
#endif
#else
constexpr bool kPoolBypass = false;
#endif

}  // namespace

void* cached_alloc(std::size_t bytes) {
  if (bytes == 0) bytes = 64;
  const std::size_t n = rounded(bytes);
  Cache& c = cache();
  {
    std::lock_guard<std::mutex> lock(c.mu);
    auto it = c.free_blocks.find(n);
    if (it != c.free_blocks.end() && !it->second.empty()) {
      void* p = it->second.back();
      it->second.pop_back();
      c.stats.cache_hits++;
      c.stats.bytes_cached -= n;
      c.stats.bytes_in_use += n;
      return p;
    }
    c.stats.system_allocs++;
    c.stats.bytes_in_use += n;
  }
  void* p = system_alloc(n);
  if (!p) throw std::bad_alloc();
  return p;
}

void cached_free(void* p, std::size_t bytes) {
  if (!p) return;
  if (bytes == 0) bytes = 64;
  const std::size_t n = rounded(bytes);
  Cache& c = cache();
  std::lock_guard<std::mutex> lock(c.mu);
  c.free_blocks[n].push_back(p);
  c.stats.bytes_cached += n;
  c.stats.bytes_in_use -= n;
}

void* pool_alloc(std::size_t bytes) {
  if (bytes > kPoolMaxBytes) return ::operator new(bytes);
  if (kPoolBypass) {
    if (void* p = std::malloc(bytes ? bytes : 1)) return p;
    throw std::bad_alloc();
  }
  PoolClass& pc = pool().classes[pool_class(bytes)];
  {
    std::lock_guard<std::mutex> lock(pc.mu);
    if (FreeBlock* b = pc.head) {
      pc.head = b->next;
      pc.hits++;
      return b;
    }
    pc.system_allocs++;
  }
  // The full class size, so any request of this class can reuse the block later.
  void* p = std::malloc((pool_class(bytes) + 1) * kPoolGrain);
  if (!p) throw std::bad_alloc();
  return p;
}

void pool_free(void* p, std::size_t bytes) noexcept {
  if (!p) return;
  if (bytes > kPoolMaxBytes) {
    ::operator delete(p);
    return;
  }
  if (kPoolBypass) {
    std::free(p);
    return;
  }
  PoolClass& pc = pool().classes[pool_class(bytes)];
  std::lock_guard<std::mutex> lock(pc.mu);
  FreeBlock* b = static_cast<FreeBlock*>(p);
  b->next = pc.head;
  pc.head = b;
}

AllocStats alloc_stats() {
  AllocStats s;
  {
    Cache& c = cache();
    std::lock_guard<std::mutex> lock(c.mu);
    s = c.stats;
  }
  for (PoolClass& pc : pool().classes) {
    std::lock_guard<std::mutex> lock(pc.mu);
    s.pool_system_allocs += pc.system_allocs;
    s.pool_hits += pc.hits;
  }
  return s;
}

void release_cached_memory() {
  {
    Cache& c = cache();
    std::lock_guard<std::mutex> lock(c.mu);
    for (auto& kv : c.free_blocks)
      for (void* p : kv.second) std::free(p);
    c.free_blocks.clear();
    c.stats.bytes_cached = 0;
  }
  for (PoolClass& pc : pool().classes) {
    std::lock_guard<std::mutex> lock(pc.mu);
    while (FreeBlock* b = pc.head) {
      pc.head = b->next;
      std::free(b);
    }
  }
}

}  // namespace choreo
