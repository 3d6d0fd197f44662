// Counts heap allocations made through operator new, so the harness can report the steady-state
// allocations of a training step. Linked only into the choreo binary (with the benchmarks).
#include <atomic>
#include <cstdlib>
#include <new>

namespace choreo::bench {
std::atomic<long> g_heap_allocations{0};
long heap_allocations() { return g_heap_allocations.load(std::memory_order_relaxed); }
}  // namespace choreo::bench

void* operator new(std::size_t n) {
  choreo::bench::g_heap_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  choreo::bench::g_heap_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
