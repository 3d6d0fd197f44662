// Readers for the expert choreographies and the CAU list (see choreography.h).
#include "apps/method/choreography.h"

#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/io.h"
#include "core/json_read.h"
#include "core/text.h"

namespace choreo::method {
namespace {
// Frame numbers (25 fps) and dance ids up to a day's worth: room for any song, and no overflow in
// end_pos - start_pos.
constexpr long long kMaxFrame = 24 * 3600 * 25;
}  // namespace

Vocabulary Vocabulary::from_tags(const std::vector<std::string>& cau_tags) {
  Vocabulary v;
  for (const std::string& t : cau_tags) {
    if (v.ids.count(t)) continue;
    v.ids[t] = static_cast<int>(v.tags.size());
    v.tags.push_back(t);
  }
  for (const char* s : {"SOD", "EOD", "NIL"}) {
    v.ids[s] = static_cast<int>(v.tags.size());
    v.tags.push_back(s);
  }
  return v;
}

int Vocabulary::id_of(const std::string& tag) const {
  auto it = ids.find(tag);
  return it == ids.end() ? nil() : it->second;
}

int ExpertDance::total_beats() const {
  int n = 0;
  for (int b : beats) n += b;
  return n;
}

double ExpertDance::beat_period_s() const {
  const int n = total_beats();
  return n > 0 ? (end_frame - start_frame) / 25.0 / n : 0.0;
}

std::vector<ExpertDance> load_expert_dances(const std::string& dir) {
  std::vector<ExpertDance> out;
  for (const char* type : {"C", "R", "T", "W"}) {
    const std::string path = dir + "/choreography/" + type + ".json";
    for (ExpertDance& d : parse_expert_dances(read_file(path), path)) out.push_back(std::move(d));
  }
  return out;
}

std::vector<ExpertDance> parse_expert_dances(const std::string& text, const std::string& path) {
  std::vector<ExpertDance> out;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": not valid JSON (" + json_error_text(e) + ")");
  }
  if (!j.is_array()) throw std::runtime_error(path + ": expected an array of dances");
  for (const auto& d : j) {
    try {
      ExpertDance e;
      e.name = d.at("name").get<std::string>();
      e.type = d.at("dance_type").get<std::string>();
      e.id = static_cast<int>(json_int(d.at("dance_id"), "dance_id", 0, kMaxFrame));
      e.start_frame = static_cast<int>(json_int(d.at("start_pos"), "start_pos", 0, kMaxFrame));
      e.end_frame = static_cast<int>(json_int(d.at("end_pos"), "end_pos", 0, kMaxFrame));
      e.movements = d.at("movements").get<std::vector<std::string>>();
      e.beats = json_ints(d.at("durations"), "durations", std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
      if (e.movements.size() != e.beats.size())
        throw std::runtime_error("movements and durations differ in length");
      if (e.end_frame <= e.start_frame) throw std::runtime_error("end_pos is not after start_pos");
      for (int b : e.beats)
        if (b <= 0 || b > 64) throw std::runtime_error("a duration of " + std::to_string(b) + " beats");
      out.push_back(std::move(e));
    } catch (const std::exception& ex) {
      const bool named = d.is_object() && d.contains("name") && d["name"].is_string();
      throw std::runtime_error(path + ": dance " + (named ? shown(d["name"].get<std::string>()) : std::string("?")) + ": " +
                               json_error_text(ex));
    }
  }
  return out;
}

std::vector<std::string> load_cau_tags(const std::string& dir, std::map<std::string, int>* beats) {
  const std::string path = dir + "/movement_interval.csv";
  return parse_cau_tags(read_file(path), path, beats);
}

std::vector<std::string> parse_cau_tags(const std::string& text, const std::string& path, std::map<std::string, int>* beats) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty file");
  // header: c3d_file,movement_tag,fake_start_frame,fake_end_frame,start_frame,end_frame,beats
  std::vector<std::string> header;
  {
    std::stringstream hs(line);
    std::string h;
    while (std::getline(hs, h, ',')) header.push_back(h);
  }
  int tag_col = -1, beats_col = -1;
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "movement_tag") tag_col = static_cast<int>(i);
    if (header[i] == "beats" || header[i] == "beats\r") beats_col = static_cast<int>(i);
  }
  if (tag_col < 0 || beats_col < 0) throw std::runtime_error(path + ": header lacks movement_tag or beats");
  std::vector<std::string> tags;
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty() || line == "\r") continue;
    std::vector<std::string> cols;
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) cols.push_back(c);
    if (static_cast<int>(cols.size()) <= std::max(tag_col, beats_col))
      throw std::runtime_error(path + ": row " + std::to_string(row) + " has too few columns");
    const std::string& tag = cols[static_cast<size_t>(tag_col)];
    tags.push_back(tag);
    std::string& b = cols[static_cast<size_t>(beats_col)];
    while (!b.empty() && (b.back() == '\r' || b.back() == ' ')) b.pop_back();
    if (beats && !b.empty()) {  // the dataset has a duplicate T-0-0 row with no beat count
      try {
        (*beats)[tag] = std::stoi(b);
      } catch (const std::exception&) {
        throw std::runtime_error(path + ": row " + std::to_string(row) + ": beats is not a number");
      }
    }
  }
  return tags;
}

}  // namespace choreo::method
