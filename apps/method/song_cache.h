// The on-disk cache of a song's stage-1 input (song_features.h): one safetensors file per song
// holding "features" [frames][14] and "beats" [n], with metadata "key" (the song's absolute path,
// size and mtime: a changed song misses), "tempo", "duration" and "fps".
#pragma once
#include <optional>
#include <string>

#include "apps/method/song_features.h"
#include "core/safetensors.h"

namespace choreo::method {

// "<absolute path>|<size>|<mtime>|features v<N>" of the song as it is now, N the front-end's
// kFeaturePipelineVersion (an entry from a build whose features differ is not reused).
std::string song_cache_key(const std::string& song_path);

// The cached input, or nullopt if the entry belongs to another key (a different or changed song).
// An entry for this key that is not what write_song_cache writes (a wrong shape, a non-finite
// value, beats out of order, a malformed number) throws "<file.path>: <problem>".
std::optional<SongInput> song_from_cache(const SafetensorsFile& file, const std::string& key);

void write_song_cache(const std::string& cache_file, const std::string& key, const SongInput& song);

}  // namespace choreo::method
