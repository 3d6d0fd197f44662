// Running independent per-song jobs on several threads. Each song is processed start to finish by
// one thread with no shared mutable state, so results do not depend on the thread count.
#pragma once
#include <cstddef>
#include <functional>

namespace choreo::audio {

// Calls fn(i) for i in [0, n) on `jobs` threads (jobs <= 1: in order on the calling thread).
// Exceptions escaping fn are the caller's bug: fn must catch and record its own errors.
void parallel_for_each(size_t n, int jobs, const std::function<void(size_t)>& fn);

// min(hardware threads, n), at least 1.
int default_jobs(size_t n);

}  // namespace choreo::audio
