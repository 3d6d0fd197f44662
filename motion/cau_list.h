// The CAU sequence a user names on the command line (`mocap stitch --cau`): tags separated by
// commas, spaces, tabs or line breaks, as typed or as the text of a file with one tag per line.
#pragma once
#include <string>
#include <vector>

namespace choreo::motion {

// The tags of `text`, in order (empty separators skipped). Throws std::invalid_argument naming
// `source` when the list is empty or an entry is not a CAU tag (motion_pack.h: check_cau_tag).
std::vector<std::string> parse_cau_list(const std::string& text, const std::string& source);

}  // namespace choreo::motion
