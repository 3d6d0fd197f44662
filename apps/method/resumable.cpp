// See resumable.h.
#include "apps/method/resumable.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace choreo::method {

std::string exact_text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

namespace {
const std::string& extra_text(const nn::CheckpointInfo& info, const std::string& key, const std::string& path) {
  auto it = info.extra.find(key);
  if (it == info.extra.end()) throw std::runtime_error(path + ": checkpoint lacks the training state '" + key + "'");
  return it->second;
}
}  // namespace

double extra_double(const nn::CheckpointInfo& info, const std::string& key, const std::string& path) {
  const std::string& s = extra_text(info, key, path);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
    throw std::runtime_error(path + ": checkpoint state '" + key + "' is not a number: '" + s + "'");
  return v;
}

long extra_long(const nn::CheckpointInfo& info, const std::string& key, const std::string& path) {
  const std::string& s = extra_text(info, key, path);
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || v < 0)
    throw std::runtime_error(path + ": checkpoint state '" + key + "' is not a non-negative integer: '" + s + "'");
  return v;
}

}  // namespace choreo::method
