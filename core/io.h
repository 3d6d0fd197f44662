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

// Inputs must be regular files (or symlinks to one): a folder would be read as garbage or an
// absurd size, and opening a FIFO, a terminal or a device blocks or never ends. Checked with
// stat() before anything opens the path. Throws "<path>: no such file", "<path>: is a folder, not
// a file" or "<path>: is a FIFO (named pipe), not a regular file" (or a device, a socket).
void require_regular_file(const std::string& path);

// One-shot helpers.
void write_file_atomic(const std::string& path, const std::string& bytes);
// The whole file, after require_regular_file; throws "<path>: cannot read (<reason>)".
std::string read_file(const std::string& path);

// FNV-1a, 64-bit: a cheap checksum that any flipped bit or zeroed block of a file changes (not a
// defence against tampering). `h` chains several buffers; hex64 formats it as 16 hex digits.
constexpr std::uint64_t kFnv1a64Start = 0xcbf29ce484222325ull;
std::uint64_t fnv1a64(const void* data, std::size_t bytes, std::uint64_t h = kFnv1a64Start);
inline std::uint64_t fnv1a64(const std::string& bytes) { return fnv1a64(bytes.data(), bytes.size()); }
std::string hex64(std::uint64_t v);

}  // namespace choreo
