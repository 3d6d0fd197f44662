// The text of a JSON library exception as it goes into our one-line error messages: the
// description without nlohmann/json's "[json.exception.<kind>.<id>] " tag, on one line, at most
// 200 characters (a parse error quotes the input it stopped at).
#pragma once
#include <exception>
#include <string>

namespace choreo {

inline std::string json_error_text(const std::exception& e) {
  std::string w = e.what();
  if (w.rfind("[json.exception.", 0) == 0) {
    const size_t close = w.find("] ");
    if (close != std::string::npos) w.erase(0, close + 2);
  }
  for (char& c : w)
    if (c == '\n' || c == '\r') c = ' ';
  if (w.size() > 200) w = w.substr(0, 200) + "...";
  return w;
}

}  // namespace choreo
