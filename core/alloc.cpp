// Caching allocator: see alloc.h for why.
#include "core/alloc.h"

#include <cstdlib>
#include <map>
#include <mutex>
#include <new>
#include <vector>

namespace choreo {
namespace {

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
  void* p = std::aligned_alloc(64, n);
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

AllocStats alloc_stats() {
  Cache& c = cache();
  std::lock_guard<std::mutex> lock(c.mu);
  return c.stats;
}

void release_cached_memory() {
  Cache& c = cache();
  std::lock_guard<std::mutex> lock(c.mu);
  for (auto& kv : c.free_blocks)
    for (void* p : kv.second) std::free(p);
  c.free_blocks.clear();
  c.stats.bytes_cached = 0;
}

}  // namespace choreo
