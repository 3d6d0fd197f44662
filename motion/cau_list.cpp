// The --cau list (see cau_list.h).
#include "motion/cau_list.h"

#include <stdexcept>

#include "motion/motion_pack.h"

namespace choreo::motion {

std::vector<std::string> parse_cau_list(const std::string& text, const std::string& source) {
  std::vector<std::string> tags;
  std::string cur;
  auto flush = [&] {
    if (cur.empty()) return;
    try {
      check_cau_tag(cur);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(source + ": entry " + std::to_string(tags.size() + 1) + ": " + e.what());
    }
    tags.push_back(cur);
    cur.clear();
  };
  for (char c : text) {
    if (c == ',' || c == '\n' || c == '\r' || c == ' ' || c == '\t') {
      flush();
    } else {
      cur += c;
    }
  }
  flush();
  if (tags.empty()) throw std::invalid_argument(source + ": no CAU tags");
  return tags;
}

}  // namespace choreo::motion
