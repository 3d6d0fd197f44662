// See timeline.h.
#include "apps/timeline.h"

#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <sstream>

namespace choreo::app {

nlohmann::json timeline_json(const std::string& song, const method::SongInput& in, const std::string& style,
                             const method::GenerateOptions& opt, const std::vector<method::GeneratedUnit>& units) {
  nlohmann::json tl;
  tl["song"] = std::filesystem::path(song).filename().string();
  tl["duration_s"] = in.duration;
  tl["tempo_bpm"] = in.tempo;
  tl["style"] = style;
  tl["seed"] = opt.seed;
  tl["temperature"] = opt.temperature;
  tl["top_k"] = opt.top_k;
  tl["units"] = nlohmann::json::array();
  for (const method::GeneratedUnit& u : units)
    tl["units"].push_back({{"tag", u.tag},
                           {"start_s", in.beats[static_cast<size_t>(u.first_beat)]},
                           {"end_s", in.beats[static_cast<size_t>(u.first_beat + u.beats)]},
                           {"beats", u.beats},
                           {"first_beat", u.first_beat}});
  return tl;
}

method::SongInput analyse_song_to_dance(const std::string& song, const std::string& command, const std::string& style,
                                        const method::FrontEnd& front_end) {
  std::cerr << command << ": analysing " << song << (front_end.name == "default" ? "" : " (" + front_end.name + " features)")
            << "\n";
  method::SongInput in = method::analyse_song(song, "", style, front_end);
  if (in.beats.size() < 8)
    throw std::runtime_error(song + ": only " + std::to_string(in.beats.size()) +
                             " beats found — too short or no rhythm to dance to");
  return in;
}

void add_generation_options(cli::Args& args) {
  args.option("--style", "S", "dance type: C (cha cha), R (rumba), T (tango), W (waltz) or auto (from the music)", "auto")
      .option("--temperature", "X", "sampling temperature over the top-k units (0 = greedy)", "0.7")
      .option("--top-k", "K", "sample among the K most likely units", "5")
      .option("--seed", "S", "seed for the unit sampling (same seed, same dance)", "0")
      .option("--include", "TAGS", "choose only among these CAUs (comma-separated, e.g. C-14-1,C-2-1)")
      .option("--exclude", "TAGS", "never choose these CAUs (comma-separated)")
      .flag("--repeat", "let a unit follow itself (the experts sometimes repeat a move)");
}

namespace {
std::vector<std::string> tag_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string t; std::getline(ss, t, ',');)
    if (!t.empty()) out.push_back(t);
  return out;
}
}  // namespace

method::GenerateOptions read_generation_options(const cli::Args& args, std::vector<std::string>* include,
                                                std::vector<std::string>* exclude) {
  method::GenerateOptions g;
  g.style = args.get("--style");
  if (g.style != "auto" && g.style != "C" && g.style != "R" && g.style != "T" && g.style != "W")
    throw cli::UsageError("--style must be C, R, T, W or auto");
  g.temperature = args.get_double("--temperature", 0, 100);
  g.top_k = args.get_int("--top-k", 1, 1000);
  g.seed = static_cast<std::uint64_t>(args.get_int("--seed", 0, 2147483647));
  g.repeat = args.has("--repeat");
  *include = tag_list(args.get("--include"));
  *exclude = tag_list(args.get("--exclude"));
  return g;
}

}  // namespace choreo::app
