// The choreography as `choreo choreograph` and `choreo dance` write it (timeline.json): the song,
// its tempo, the options that chose the moves, and each unit with its tag, beats and times.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/cli.h"
#include "apps/method/song_features.h"
#include "apps/method/stage1.h"

namespace choreo::app {

nlohmann::json timeline_json(const std::string& song, const method::SongInput& in, const std::string& style,
                             const method::GenerateOptions& opt, const std::vector<method::GeneratedUnit>& units);

// The song analysed for choosing moves: its features and beats, refused (naming the file) when it
// has fewer than 8 beats to dance to. `command` prefixes the progress line.
// `style`: the user's --style — C, R, T, W: the beats are tracked in that dance's tempo range; auto:
// in the union of the four (audio/style_tempo.h).
method::SongInput analyse_song_to_dance(const std::string& song, const std::string& command, const std::string& style,
                                        const method::FrontEnd& front_end = {});

// The generation flags both commands take: --style, --temperature, --top-k, --seed, --include,
// --exclude; and reading them back (the tag lists are comma-separated).
void add_generation_options(cli::Args& args);
method::GenerateOptions read_generation_options(const cli::Args& args, std::vector<std::string>* include,
                                                std::vector<std::string>* exclude);

}  // namespace choreo::app
