// Event-time text files (see times_io.h).
#include "audio/times_io.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "core/io.h"

namespace choreo::audio {

std::vector<double> read_times(const std::string& path) {
  const std::string text = read_file(path);
  std::istringstream in(text);
  std::string line;
  std::vector<double> times;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    size_t a = line.find_first_not_of(" \t\r");
    if (a == std::string::npos || line[a] == '#') continue;
    const char* s = line.c_str() + a;
    char* end = nullptr;
    const double v = std::strtod(s, &end);
    if (end == s || (*end && !std::isspace(static_cast<unsigned char>(*end))))
      throw std::runtime_error(path + ": line " + std::to_string(lineno) + ": '" + line + "' is not a time in seconds");
    if (!std::isfinite(v) || v < 0)
      throw std::runtime_error(path + ": line " + std::to_string(lineno) + ": time " + line.substr(a) + " is negative or not finite");
    if (!times.empty() && v < times.back())
      throw std::runtime_error(path + ": line " + std::to_string(lineno) + ": times go backwards");
    times.push_back(v);
  }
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
