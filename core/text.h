// Input text quoted in an error message: control characters written as escapes (\n, \t, \xNN) and
// anything past `max` characters cut with "...", so a name read from a hostile file can neither
// break the message's single line nor bury it.
#pragma once
#include <cstdio>
#include <string>

namespace choreo {

inline std::string shown(const std::string& s, size_t max = 80) {
  std::string out;
  for (size_t i = 0; i < s.size() && i < max; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if (c == '\t') out += "\\t";
    else if (c < 0x20 || c == 0x7F) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (s.size() > max) out += "...";
  return out;
}

}  // namespace choreo
