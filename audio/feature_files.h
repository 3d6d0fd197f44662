// The files `choreo features` writes for one song, in one folder DIR/<name>/:
//   features.safetensors  "features" [T][14] at 100 fps (chroma C..B held from 10 fps, beat
//                         activation, onset activation) and "chroma" [T10][12] at 10 fps; metadata:
//                         format, fps, chroma_fps, channels, frames, sample_rate (analysis),
//                         source_sample_rate, source_channels, duration, tempo, beats, onsets,
//                         beat_activation, source (the input path)
//   beats.txt, onsets.txt one time in seconds per line (madmom's format)
//   tempo.txt             the tempo in bpm
// The folder appears complete or not at all: everything is written into a hidden temporary folder
// beside it, which is then renamed into place (replacing an older result).
#pragma once
#include <string>

#include "audio/decode.h"
#include "audio/features.h"

namespace choreo::audio {

constexpr const char* kFeatureFormat = "choreo-audio-features-1";

void write_song_outputs(const std::string& out_dir, const std::string& name, const SongFeatures& f,
                        const std::string& source_path, const DecodedInfo& info);

}  // namespace choreo::audio
