// See song_features.h.
#include "apps/method/song_features.h"

#include <filesystem>
#include <functional>

#include "apps/method/song_cache.h"
#include "audio/decode.h"
#include "audio/features.h"
#include "audio/style_tempo.h"

namespace fs = std::filesystem;

namespace choreo::method {

SongInput analyse_song(const std::string& path, const std::string& cache_dir, const std::string& style,
                       const FrontEnd& front_end) {
  std::string cache_file, key;
  if (!cache_dir.empty()) {
    fs::create_directories(cache_dir);
    key = song_cache_key(path) + (style.empty() ? "" : "|style " + style) +
          (front_end.name == "default" ? "" : "|features " + front_end.name);
    cache_file = cache_dir + "/" + std::to_string(std::hash<std::string>{}(key)) + ".safetensors";
    if (fs::exists(cache_file)) {
      try {
        if (std::optional<SongInput> cached = song_from_cache(load_safetensors(cache_file), key)) {
          cached->path = path;
          return std::move(*cached);
        }
      } catch (const std::exception&) {
        // a stale or damaged cache entry: recompute below and overwrite it
      }
    }
  }
  SongInput s;
  s.path = path;
  audio::Audio a = audio::load_audio(path);
  audio::FeatureOptions fo = front_end.options;
  if (!style.empty()) audio::use_style_tempo(fo.dbn, style);
  audio::SongFeatures f = audio::extract_features(a.samples, fo);
  s.music.x = f.model_input();
  s.music.frames = f.frames;
  s.music.channels = audio::kModelChannels;
  s.beats = f.beats;
  s.tempo = f.tempo;
  s.duration = f.duration;
  if (!cache_file.empty()) write_song_cache(cache_file, key, s);
  return s;
}

}  // namespace choreo::method
