// See shared_data.h.
#include "tests/support/shared_data.h"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sys/wait.h>

#include <catch2/catch.hpp>

namespace fs = std::filesystem;

namespace choreo::test {

std::string shared_data_dir() {
  const char* env = std::getenv("CHOREO_SHARED_DATA");
  std::string dir = env && *env ? env : CHOREO_SHARED_DATA;
  if (!fs::is_directory(dir))
    FAIL("the real-data folder " << dir << " is missing: this test needs ../shared/data beside the repo "
         "(or set CHOREO_SHARED_DATA)");
  return dir;
}

std::string shared_path(const std::string& rel) {
  std::string p = shared_data_dir() + "/" + rel;
  if (!fs::exists(p)) FAIL("real-data file " << p << " is missing (this test needs it)");
  return p;
}

std::string source_dir() { return CHOREO_SOURCE_DIR; }
std::string choreo_binary() { return CHOREO_BINARY; }

std::string make_temp_dir(const std::string& tag) {
  std::string tmpl = (fs::temp_directory_path() / ("choreo-" + tag + "-XXXXXX")).string();
  if (!mkdtemp(tmpl.data())) FAIL("cannot create a temporary directory " << tmpl);
  return tmpl;
}

int run_command(const std::string& cmd, std::string* output) {
  std::string full = cmd + " 2>&1";
  FILE* p = popen(full.c_str(), "r");
  if (!p) return -1;
  std::array<char, 4096> buf;
  std::string out;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  int status = pclose(p);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace choreo::test
