// See output_set.h.
#include "apps/output_set.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <unistd.h>

namespace fs = std::filesystem;

namespace choreo::app {

OutputSet::OutputSet(std::string dir, std::vector<std::string> names) : dir_(std::move(dir)), names_(std::move(names)) {
  std::error_code ec;
  if (fs::exists(dir_, ec) && !fs::is_directory(dir_, ec)) throw std::runtime_error(dir_ + ": exists and is not a folder");
  for (const std::string& n : names_)
    if (fs::is_directory(fs::path(dir_) / n, ec))
      throw std::runtime_error((fs::path(dir_) / n).string() + ": is a folder, where the output file " + n + " would go");
  fs::path target = fs::absolute(dir_, ec).lexically_normal();
  if (target.filename().empty()) target = target.parent_path();
  fs::create_directories(target.parent_path(), ec);
  for (int k = 0;; ++k) {
    fs::path s = target.parent_path() / ("." + target.filename().string() + ".partial-" + std::to_string(getpid()) + "-" +
                                          std::to_string(k));
    if (fs::create_directory(s, ec)) {
      staging_ = s.string();
      break;
    }
    if (k > 100) throw std::runtime_error(dir_ + ": cannot create a staging folder beside it (" + ec.message() + ")");
  }
}

OutputSet::~OutputSet() {
  std::error_code ec;
  if (!staging_.empty()) fs::remove_all(staging_, ec);
}

std::string OutputSet::staged(const std::string& name) const {
  if (std::find(names_.begin(), names_.end(), name) == names_.end())
    throw std::logic_error("OutputSet: " + name + " was not declared");
  return (fs::path(staging_) / name).string();
}

std::string OutputSet::final_path(const std::string& name) const { return (fs::path(dir_) / name).string(); }

void OutputSet::commit() {
  if (committed_) return;
  for (const std::string& n : names_)
    if (!fs::exists(fs::path(staging_) / n)) throw std::logic_error("OutputSet: " + n + " was never written");
  std::error_code ec;
  if (!fs::exists(dir_, ec)) {
    fs::rename(staging_, dir_, ec);  // a new folder appears whole
    if (!ec) {
      staging_.clear();
      committed_ = true;
      return;
    }
  }
  fs::create_directories(dir_, ec);
  for (const std::string& n : names_) {
    fs::rename(fs::path(staging_) / n, fs::path(dir_) / n, ec);
    if (ec) throw std::runtime_error(final_path(n) + ": cannot move the output into place: " + ec.message());
  }
  committed_ = true;
}

}  // namespace choreo::app
