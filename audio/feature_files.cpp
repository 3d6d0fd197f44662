// Atomic per-song output folder (see feature_files.h).
#include "audio/feature_files.h"

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <unistd.h>

#include "audio/times_io.h"
#include "core/io.h"
#include "core/safetensors.h"

namespace choreo::audio {
namespace fs = std::filesystem;

namespace {
std::string fmt(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
std::string unique_suffix() {
  static std::atomic<unsigned> counter{0};
  return std::to_string(getpid()) + "-" + std::to_string(counter++);
}
}  // namespace

void write_song_outputs(const std::string& out_dir, const std::string& name, const SongFeatures& f,
                        const std::string& source_path, const DecodedInfo& info) {
  const fs::path final_dir = fs::path(out_dir) / name;
  const fs::path tmp = fs::path(out_dir) / ("." + name + ".tmp-" + unique_suffix());
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error(out_dir + ": cannot create the output folder (" + ec.message() + ")");
  fs::create_directory(tmp, ec);
  if (ec) throw std::runtime_error(tmp.string() + ": cannot create (" + ec.message() + ")");
  try {
    std::string channels;
    for (const auto& c : model_channel_names()) channels += (channels.empty() ? "" : ",") + c;
    const std::map<std::string, std::string> meta{
        {"format", kFeatureFormat},
        {"fps", std::to_string(kFeatureFps)},
        {"chroma_fps", std::to_string(kChromaFps)},
        {"channels", channels},
        {"frames", std::to_string(f.frames)},
        {"sample_rate", std::to_string(kAnalysisRate)},
        {"source_sample_rate", std::to_string(info.source_rate)},
        {"source_channels", std::to_string(info.source_channels)},
        {"duration", fmt(f.duration, 4)},
        {"tempo", fmt(f.tempo, 2)},
        {"beats", std::to_string(f.beats.size())},
        {"onsets", std::to_string(f.onsets.size())},
        {"beat_activation", f.beat_activation_name},
        {"source", source_path},
    };
    const std::vector<float> m = f.model_input();
    std::vector<std::pair<std::string, Tensor>> tensors;
    tensors.emplace_back("features", Tensor::from(Shape{index_t(f.frames), kModelChannels}, std::vector<real>(m.begin(), m.end())));
    tensors.emplace_back("chroma", Tensor::from(Shape{index_t(f.chroma_frames), 12}, std::vector<real>(f.chroma.begin(), f.chroma.end())));
    save_safetensors((tmp / "features.safetensors").string(), tensors, meta);
    write_times((tmp / "beats.txt").string(), f.beats);
    write_times((tmp / "onsets.txt").string(), f.onsets);
    write_file_atomic((tmp / "tempo.txt").string(), fmt(f.tempo, 2) + "\n");
    // Swap into place: an older result moves aside first and is removed once the new one is in.
    fs::path old;
    if (fs::exists(final_dir)) {
      old = fs::path(out_dir) / ("." + name + ".old-" + unique_suffix());
      fs::rename(final_dir, old);
    }
    fs::rename(tmp, final_dir);
    if (!old.empty()) fs::remove_all(old, ec);
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(tmp, ec);
    throw std::runtime_error(final_dir.string() + ": cannot write (" + e.code().message() + ")");
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

}  // namespace choreo::audio
