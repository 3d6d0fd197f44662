// Atomic file output: write to a temporary file beside the target, rename over it on commit().
// A writer destroyed without commit() removes its temporary file, so an error never leaves a
// partial output behind.
#pragma once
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

}  // namespace choreo
