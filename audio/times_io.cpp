// Event-time text files (see times_io.h).
#include "audio/times_io.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "core/io.h"

namespace choreo::audio {

namespace {

// Length of the decimal number at the start of `s` ([-]digits[.digits][e[+-]digits] or
// [-].digits...), 0 if there is none. The sign is read so that a negative time gets its own message.
size_t decimal_length(const char* s) {
  size_t i = 0, digits = 0;
  if (s[i] == '-') ++i;
  while (std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  if (s[i] == '.') {
    ++i;
    while (std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  }
  if (digits == 0) return 0;
  if (s[i] == 'e' || s[i] == 'E') {
    size_t j = i + 1;
    if (s[j] == '+' || s[j] == '-') ++j;
    if (!std::isdigit(static_cast<unsigned char>(s[j]))) return 0;
    while (std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
    i = j;
  }
  return i;
}

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

}  // namespace

std::vector<double> read_times(const std::string& path, EmptyTimes empty) {
  return parse_times(read_file(path), path, empty);
}

std::vector<double> parse_times(const std::string& text, const std::string& path, EmptyTimes empty) {
  std::istringstream in(text);
  std::string line;
  std::vector<double> times;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    // The checks below walk the line as a C string; a NUL would hide what follows it.
    if (line.find('\0') != std::string::npos)
      throw std::runtime_error(path + ": line " + std::to_string(lineno) + ": holds a NUL byte (not a text file of times)");
    const size_t a = line.find_first_not_of(" \t\r");
    if (a == std::string::npos || line[a] == '#') continue;
    const std::string where = path + ": line " + std::to_string(lineno) + ": ";
    const size_t last = line.find_last_not_of(" \t\r");
    const std::string shown = line.substr(a, last - a + 1);
    const char* s = line.c_str() + a;
    const size_t n = decimal_length(s);
    if (n == 0 || (s[n] && !is_blank(s[n]))) throw std::runtime_error(where + "'" + shown + "' is not a time in seconds");
    // What follows the time: nothing, or a whole beat-in-bar number (madmom's .beats).
    size_t k = n;
    while (s[k] && is_blank(s[k])) ++k;
    if (s[k]) {
      size_t d = k;
      while (std::isdigit(static_cast<unsigned char>(s[d]))) ++d;
      size_t rest = d;
      while (s[rest] && is_blank(s[rest])) ++rest;
      if (d == k || s[rest])
        throw std::runtime_error(where + "'" + shown + "' holds more than one time (one time per line; a second column may only be a whole beat number)");
    }
    const double v = std::strtod(s, nullptr);
    if (s[0] == '-' && v != 0) throw std::runtime_error(where + "time " + std::string(s, n) + " is negative");
    if (!(v <= kMaxEventTime)) throw std::runtime_error(where + "time " + std::string(s, n) + " s is beyond 24 hours");
    if (!times.empty() && !(v > times.back()))
      throw std::runtime_error(where + "time " + std::string(s, n) + " does not come after the previous one (times must increase)");
    times.push_back(v);
  }
  if (times.empty() && empty == EmptyTimes::refuse) throw std::runtime_error(path + ": holds no times");
  return times;
}

std::string format_times(const std::vector<double>& times, int decimals) {
  std::string out;
  char buf[64];
  for (double t : times) {
    std::snprintf(buf, sizeof buf, "%.*f\n", decimals, t);
    out += buf;
  }
  return out;
}

void write_times(const std::string& path, const std::vector<double>& times, int decimals) {
  write_file_atomic(path, format_times(times, decimals));
}

}  // namespace choreo::audio
