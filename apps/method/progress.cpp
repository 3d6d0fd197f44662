// See progress.h.
#include "apps/method/progress.h"

#include <cstdio>

namespace choreo::method {

Progress::Progress(std::string what, long total, long already)
    : what_(std::move(what)),
      total_(total),
      done_(already),
      already_(already),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

void Progress::tick(const std::string& stage, double loss) {
  done_++;
  const auto now = std::chrono::steady_clock::now();
  if (done_ < total_ && std::chrono::duration<double>(now - last_print_).count() < 0.5) return;
  last_print_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? (done_ - already_) / elapsed : 0;
  const double eta = rate > 0 ? (total_ - done_) / rate : 0;
  if (loss != kNoLoss)
    std::fprintf(stderr, "\r%s: %s  step %ld/%ld  loss %.4f  %.2f steps/s  ETA %.0f s   ", what_.c_str(), stage.c_str(),
                 done_, total_, loss, rate, eta);
  else
    std::fprintf(stderr, "\r%s: %s  %ld/%ld  %.2f/s  ETA %.0f s   ", what_.c_str(), stage.c_str(), done_, total_, rate, eta);
  std::fflush(stderr);
}

void Progress::note(const std::string& line) { std::fprintf(stderr, "\n%s: %s\n", what_.c_str(), line.c_str()); }

void Progress::done() {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "\n%s: done, %ld steps in %.1f s\n", what_.c_str(), done_ - already_, elapsed);
}

}  // namespace choreo::method
