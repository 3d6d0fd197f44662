// Atomic file output: write to a temporary file beside the target, rename over it on commit().
// A writer destroyed without commit() removes its temporary file, so an error never leaves a
// partial output behind.
#pragma once
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

namespace choreo {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);  // throws std::runtime_error("<path>: cannot write ...")
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::ofstream& stream() { return out_; }
  void commit();  // flush, check, rename; throws naming the path on failure

 private:
  std::string path_, tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

// One-shot helpers.
void write_file_atomic(const std::string& path, const std::string& bytes);
std::string read_file(const std::string& path);  // whole file; throws "<path>: cannot read: <reason>"

// FNV-1a, 64-bit: a cheap checksum that any flipped bit or zeroed block of a file changes (not a
// defence against tampering). `h` chains several buffers; hex64 formats it as 16 hex digits.
constexpr std::uint64_t kFnv1a64Start = 0xcbf29ce484222325ull;
std::uint64_t fnv1a64(const void* data, std::size_t bytes, std::uint64_t h = kFnv1a64Start);
inline std::uint64_t fnv1a64(const std::string& bytes) { return fnv1a64(bytes.data(), bytes.size()); }
std::string hex64(std::uint64_t v);

}  // namespace choreo
