// See assets.h.
#include "apps/assets.h"

#include <cstdlib>
#include <filesystem>

#include "motion/motion_pack.h"

namespace choreo::app {

std::string assets_dir() {
  if (const char* env = std::getenv("CHOREO_ASSETS")) return env;
  return std::filesystem::path(motion::MotionPack::default_dir()).parent_path().string();
}

std::string resolve_asset(const std::string& value) {
  const std::string key = "<assets>";
  return value.rfind(key, 0) == 0 ? assets_dir() + value.substr(key.size()) : value;
}

}  // namespace choreo::app
