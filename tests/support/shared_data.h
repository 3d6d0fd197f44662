// Locating ../shared/data for tests that use real data. Such tests FAIL (never skip) with a clear
// message when the folder or the file is absent.
#pragma once
#include <string>

namespace choreo::test {

// The shared data folder (env CHOREO_SHARED_DATA overrides the build-time default); fails the
// current test with a clear message if it does not exist.
std::string shared_data_dir();
// shared_data_dir() + "/" + rel, failing the current test if that file or folder is missing.
std::string shared_path(const std::string& rel);
// The repository's source folder and the built `choreo` binary (for end-to-end tests).
std::string source_dir();
std::string choreo_binary();
// A fresh empty temporary directory, unique per call.
std::string make_temp_dir(const std::string& tag);
// Runs a shell command, returns its exit status; stdout+stderr go to `output` if given.
int run_command(const std::string& cmd, std::string* output = nullptr);

}  // namespace choreo::test
