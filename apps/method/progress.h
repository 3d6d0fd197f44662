// Progress lines on stderr for long work: what, step i/n, the latest loss, rate and ETA. At most
// a few lines per second; a final line when done.
#pragma once
#include <chrono>
#include <string>

namespace choreo::method {

class Progress {
 public:
  // `already`: units done before this process started (a resumed run); the rate counts only new ones.
  Progress(std::string what, long total, long already = 0);
  static constexpr double kNoLoss = -1e300;
  void tick(const std::string& stage, double loss = kNoLoss);  // one unit of work done
  void note(const std::string& line);                         // a line of its own (e.g. validation)
  void done();

 private:
  std::string what_;
  long total_, done_ = 0, already_ = 0;
  std::chrono::steady_clock::time_point start_, last_print_;
};

}  // namespace choreo::method
