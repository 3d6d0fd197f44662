// Event-time text files as madmom writes them: one time in seconds per line. A line holds exactly
// one decimal number (digits, an optional fraction and exponent: "0.5", ".5", "5e-1"); madmom's
// beat files with the beat's position in the bar ("0.0913\t1") are read too: a second column is
// accepted only when it is a whole number, and ignored. Blank lines and lines starting with '#'
// are skipped. Anything else — two times on a line, hex, inf, nan, a negative time, a time beyond
// kMaxEventTime, times that do not increase — is an error naming the file and line.
#pragma once
#include <string>
#include <vector>

namespace choreo::audio {

constexpr double kMaxEventTime = 24 * 3600.0;  // s: no recording this tool reads lasts a day

enum class EmptyTimes { refuse, allow };

// Throws "<path>: line N: ..." on a malformed line, and "<path>: holds no times" on a file without
// any time unless `empty` is EmptyTimes::allow (a reference must hold events; an estimate of a
// silent recording may not).
std::vector<double> read_times(const std::string& path, EmptyTimes empty = EmptyTimes::refuse);
// The same for the text of such a file; `name` stands for its path in the errors.
std::vector<double> parse_times(const std::string& text, const std::string& name, EmptyTimes empty = EmptyTimes::refuse);
// "%.2f"-style (10 ms at 100 fps) one time per line, written atomically.
std::string format_times(const std::vector<double>& times, int decimals = 2);
void write_times(const std::string& path, const std::vector<double>& times, int decimals = 2);

}  // namespace choreo::audio
