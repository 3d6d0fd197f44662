// See song_features.h.
#include "apps/method/song_features.h"

#include <filesystem>
#include <functional>
#include <sstream>

#include "audio/decode.h"
#include "audio/features.h"
#include "audio/style_tempo.h"
#include "core/safetensors.h"

namespace fs = std::filesystem;

namespace choreo::method {
namespace {

std::string cache_key(const std::string& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto mtime = fs::last_write_time(path, ec).time_since_epoch().count();
  std::ostringstream k;
  k << fs::absolute(path).string() << '|' << size << '|' << mtime;
  return k.str();
}

}  // namespace

SongInput analyse_song(const std::string& path, const std::string& cache_dir, const std::string& style) {
  SongInput s;
  s.path = path;
  std::string cache_file;
  if (!cache_dir.empty()) {
    fs::create_directories(cache_dir);
    const std::string key = cache_key(path) + (style.empty() ? "" : "|style " + style);
    cache_file = cache_dir + "/" + std::to_string(std::hash<std::string>{}(key)) + ".safetensors";
    if (fs::exists(cache_file)) {
      try {
        SafetensorsFile f = load_safetensors(cache_file);
        if (f.metadata.count("key") && f.metadata.at("key") == key) {
          const Tensor& x = f.at("features");
          s.music.frames = static_cast<int>(x.size(0));
          s.music.channels = static_cast<int>(x.size(1));
          s.music.x.assign(x.data(), x.data() + x.numel());
          const Tensor& b = f.at("beats");
          for (index_t i = 0; i < b.numel(); ++i) s.beats.push_back(b.data()[i]);
          s.tempo = std::stod(f.metadata.at("tempo"));
          s.duration = std::stod(f.metadata.at("duration"));
          return s;
        }
      } catch (const std::exception&) {
        // a stale or damaged cache entry: recompute below and overwrite it
      }
    }
  }
  audio::Audio a = audio::load_audio(path);
  audio::FeatureOptions fo;
  if (!style.empty()) audio::use_style_tempo(fo.dbn, style);
  audio::SongFeatures f = audio::extract_features(a.samples, fo);
  s.music.x = f.model_input();
  s.music.frames = f.frames;
  s.music.channels = audio::kModelChannels;
  s.beats = f.beats;
  s.tempo = f.tempo;
  s.duration = f.duration;
  if (!cache_file.empty()) {
    Tensor x = Tensor::empty({s.music.frames, s.music.channels});
    for (size_t i = 0; i < s.music.x.size(); ++i) x.data()[i] = s.music.x[i];
    Tensor b = Tensor::empty({static_cast<index_t>(s.beats.size())});
    for (size_t i = 0; i < s.beats.size(); ++i) b.data()[i] = static_cast<real>(s.beats[i]);
    save_safetensors(cache_file, {{"features", x}, {"beats", b}},
                     {{"key", cache_key(path) + (style.empty() ? "" : "|style " + style)}, {"tempo", std::to_string(s.tempo)}, {"duration", std::to_string(s.duration)},
                      {"fps", "100"}});
  }
  return s;
}

}  // namespace choreo::method
