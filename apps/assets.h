// Where the shipped assets are (the motion pack, the trained weights): $CHOREO_ASSETS, else the
// assets/ folder the build was configured from. Option defaults name them as "<assets>/...".
#pragma once
#include <string>

namespace choreo::app {

std::string assets_dir();
// `value` with a leading "<assets>" replaced by assets_dir(); any other value unchanged.
std::string resolve_asset(const std::string& value);

}  // namespace choreo::app
