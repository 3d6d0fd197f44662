// The song feature cache (see song_cache.h). Everything a cache file holds is checked before use,
// so a damaged entry is recomputed instead of feeding stage 1 a matrix of the wrong shape.
#include "apps/method/song_cache.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "audio/features.h"

namespace fs = std::filesystem;

namespace choreo::method {
namespace {

double metadata_number(const SafetensorsFile& f, const std::string& key) {
  auto it = f.metadata.find(key);
  if (it == f.metadata.end()) throw std::runtime_error(f.path + ": feature cache entry lacks '" + key + "'");
  const std::string& s = it->second;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v) || v < 0)
    throw std::runtime_error(f.path + ": feature cache '" + key + "' is not a non-negative number");
  return v;
}

}  // namespace

std::string song_cache_key(const std::string& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto mtime = fs::last_write_time(path, ec).time_since_epoch().count();
  std::ostringstream k;
  k << fs::absolute(path).string() << '|' << size << '|' << mtime << "|features v" << audio::kFeaturePipelineVersion;
  return k.str();
}

std::optional<SongInput> song_from_cache(const SafetensorsFile& f, const std::string& key) {
  auto k = f.metadata.find("key");
  if (k == f.metadata.end() || k->second != key) return std::nullopt;
  auto fail = [&](const std::string& problem) { throw std::runtime_error(f.path + ": feature cache entry: " + problem); };
  const Tensor* x = f.find("features");
  const Tensor* b = f.find("beats");
  if (!x || !b) fail("lacks the features or beats tensor");
  if (x->dim() != 2 || x->size(0) < 1 || x->size(1) != audio::kModelChannels)
    fail("features has shape " + x->shape().str() + ", not [frames, " + std::to_string(audio::kModelChannels) + "]");
  if (x->size(0) > (1 << 30) / audio::kModelChannels) fail("features has too many frames");
  if (b->dim() != 1) fail("beats has shape " + b->shape().str() + ", not [n]");
  SongInput s;
  s.music.frames = static_cast<int>(x->size(0));
  s.music.channels = audio::kModelChannels;
  s.music.x.assign(x->data(), x->data() + x->numel());
  for (size_t i = 0; i < s.music.x.size(); ++i)
    if (!std::isfinite(s.music.x[i])) fail("features value " + std::to_string(i) + " is not finite");
  for (index_t i = 0; i < b->numel(); ++i) {
    const double t = b->data()[i];
    if (!std::isfinite(t) || t < 0 || (!s.beats.empty() && !(t > s.beats.back()))) fail("beat times are not increasing, non-negative numbers");
    s.beats.push_back(t);
  }
  s.tempo = metadata_number(f, "tempo");
  s.duration = metadata_number(f, "duration");
  return s;
}

void write_song_cache(const std::string& cache_file, const std::string& key, const SongInput& s) {
  Tensor x = Tensor::empty({s.music.frames, s.music.channels});
  for (size_t i = 0; i < s.music.x.size(); ++i) x.data()[i] = s.music.x[i];
  Tensor b = Tensor::empty({static_cast<index_t>(s.beats.size())});
  for (size_t i = 0; i < s.beats.size(); ++i) b.data()[i] = static_cast<real>(s.beats[i]);
  save_safetensors(cache_file, {{"features", x}, {"beats", b}},
                   {{"key", key}, {"tempo", std::to_string(s.tempo)}, {"duration", std::to_string(s.duration)}, {"fps", "100"}});
}

}  // namespace choreo::method
