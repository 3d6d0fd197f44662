// Thread pool for independent songs (see parallel.h).
#include "audio/parallel.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace choreo::audio {

void parallel_for_each(size_t n, int jobs, const std::function<void(size_t)>& fn) {
  if (jobs <= 1 || n <= 1) {
    for (size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<size_t> next{0};
  std::vector<std::thread> pool;
  for (int j = 0; j < std::min<int>(jobs, int(n)); ++j)
    pool.emplace_back([&] {
      for (size_t i; (i = next++) < n;) fn(i);
    });
  for (auto& t : pool) t.join();
}

int default_jobs(size_t n) {
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  return int(std::max<size_t>(1, std::min<size_t>(hw, n)));
}

}  // namespace choreo::audio
