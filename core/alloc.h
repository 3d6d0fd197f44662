// Caching allocator for tensor storage. Freed blocks are kept in per-size free lists and handed
// out again for the same size, so the steady state of a training loop (same shapes every step)
// neither calls the system allocator nor page-faults on fresh memory. Thread-safe.
#pragma once
#include <cstddef>

namespace choreo {

void* cached_alloc(std::size_t bytes);  // 64-byte aligned; never returns nullptr (throws bad_alloc)
void cached_free(void* p, std::size_t bytes);

struct AllocStats {
  long system_allocs = 0;  // blocks obtained from the system (cache misses)
  long cache_hits = 0;     // blocks reused from the cache
  std::size_t bytes_cached = 0;
  std::size_t bytes_in_use = 0;
};
AllocStats alloc_stats();
void release_cached_memory();  // returns every free cached block to the system

}  // namespace choreo
