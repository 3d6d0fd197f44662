// Event-time text files as madmom writes them: one time in seconds per line. Reading accepts
// madmom/mir_eval annotation files too: the first number of each line counts (a second column such
// as a beat number is ignored), blank lines and lines starting with '#' are skipped.
#pragma once
#include <string>
#include <vector>

namespace choreo::audio {

// Throws "<path>: line N: ..." on anything that is not a finite, non-negative time; times must
// not decrease.
std::vector<double> read_times(const std::string& path);
// "%.2f"-style (10 ms at 100 fps) one time per line, written atomically.
std::string format_times(const std::vector<double>& times, int decimals = 2);
void write_times(const std::string& path, const std::vector<double>& times, int decimals = 2);

}  // namespace choreo::audio
