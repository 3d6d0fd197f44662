// All-or-nothing output for commands that write several files into one folder: every file is
// first written into a staging folder beside the target (same file system), and only when all of
// them are complete does commit() move them into place. A failure before commit() leaves the
// target folder exactly as it was; the staging folder is removed.
#pragma once
#include <string>
#include <vector>

namespace choreo::app {

class OutputSet {
 public:
  // `names` are the files the command will write. Throws before anything is written if `dir`
  // exists and is not a folder, or if one of the names exists there as a folder.
  OutputSet(std::string dir, std::vector<std::string> names);
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // Where to write `name` (one of the names) now: inside the staging folder.
  std::string staged(const std::string& name) const;
  // Where `name` ends up.
  std::string final_path(const std::string& name) const;
  // Moves every staged file into place (a new target folder is moved whole).
  void commit();

 private:
  std::string dir_, staging_;
  std::vector<std::string> names_;
  bool committed_ = false;
};

}  // namespace choreo::app
