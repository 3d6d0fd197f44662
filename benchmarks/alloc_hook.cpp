// Counts heap allocations so the harness can report the steady-state allocations of a training step.
// Linked only into the choreo binary (with the benchmarks).
//
// It counts at the C allocator, not only operator new: Eigen, libstdc++ and the C library allocate
// with malloc/posix_memalign, which an operator-new hook never sees. glibc lets a program replace the
// malloc family and still reach its own through the __libc_* entry points; operator new and the
// tensor cache end up here too, so every heap block is counted exactly once. Under AddressSanitizer
// the count comes from ASan's allocation hook instead (see below), so the sanitizer build runs the
// real binary.
//
// CHOREO_ALLOC_TRACE=1 prints a raw backtrace of every allocation inside a counted repetition to
// stderr (symbolise with addr2line -Cfe choreo), to find where the remaining ones come from.
#include <execinfo.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>

namespace choreo::bench {
std::atomic<long> g_heap_allocations{0};
std::atomic<bool> g_trace{false};
long heap_allocations() { return g_heap_allocations.load(std::memory_order_relaxed); }
void trace_allocations(bool on) {
  static const bool wanted = [] {
    const char* e = std::getenv("CHOREO_ALLOC_TRACE");
    return e && *e == '1';
  }();
  g_trace.store(on && wanted, std::memory_order_relaxed);
}
}  // namespace choreo::bench

namespace {
thread_local bool t_in_trace = false;
inline void count() {
  choreo::bench::g_heap_allocations.fetch_add(1, std::memory_order_relaxed);
  if (choreo::bench::g_trace.load(std::memory_order_relaxed) && !t_in_trace) {
    t_in_trace = true;  // backtrace() may allocate on its first call
    void* frames[24];
    const int n = backtrace(frames, 24);
    (void)!write(2, "alloc:\n", 7);
    backtrace_symbols_fd(frames, n, 2);
    t_in_trace = false;
  }
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
#define CHOREO_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CHOREO_ASAN 1
#endif
#endif

#ifdef CHOREO_ASAN
// AddressSanitizer owns the malloc family (replacing it as below would bypass ASan's allocator and
// crash at the first free). It calls a registered hook on every allocation instead: count there.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*on_malloc)(const volatile void*, std::size_t),
                                                         void (*on_free)(const volatile void*));
namespace {
void on_malloc(const volatile void*, std::size_t) { count(); }
void on_free(const volatile void*) {}
const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t k, std::size_t n) {
  count();
  return __libc_calloc(k, n);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t align, std::size_t n) {
  count();
  return __libc_memalign(align, n);
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  count();
  return __libc_memalign(align, n);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  if (align < sizeof(void*) || (align & (align - 1)) != 0) return EINVAL;
  count();
  void* p = __libc_memalign(align, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}  // extern "C"
#endif  // CHOREO_ASAN
