// The motion pack: the CAU clip library in a compact, shippable form. A folder with index.json
// (skeletons, per-CAU metadata: beats, kinematic beats, beat anchors, where its frames are; the
// size and checksum of every clip file) and one binary file per dance type (clips_C.bin ...).
// Each frame is the root position (3 x float32, mm) followed by every joint's local rotation as a
// 48-bit "smallest three" code (3 x 15 bits + the dropped index, quat.h; at most 0.009 degrees
// off), little-endian, 6 bytes per joint.
//
// MotionPack loads it: list CAUs, their beats, and get a clip as rotations + root at 80 fps.
#pragma once
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "motion/cau_library.h"
#include "motion/skeleton.h"

namespace choreo::motion {

struct PackStats {
  size_t clips = 0, frames = 0, bytes = 0;
  std::vector<std::pair<std::string, size_t>> files;  // name, bytes
};

// Names the pack stores and turns into file names: 1-64 letters, digits, '-' or '_', not starting
// with '-'. Throws std::invalid_argument("<what> '<name>' ...") otherwise. Used by the writer and
// the reader alike, so a pack is never written that the reader would refuse.
void check_pack_name(const std::string& name, const std::string& what);
// A CAU tag ("C-14-1", "NIL"): a pack name starting with a letter.
void check_cau_tag(const std::string& tag);
// The dance type of a tag, which names its clip file: "C" for "C-14-1".
std::string cau_dance_type(const std::string& tag);

// Writes the pack folder (created if needed; each file written atomically). Every field the loader
// checks is checked first: a library the loader would refuse throws "<dir>: not written: ..."
// before anything is written. The index is written last and lists each clip file's size and
// FNV-1a 64 checksum.
PackStats write_motion_pack(const CauLibrary& lib, const std::string& dir, const std::string& source_note);

struct CauInfo {
  std::string tag, dance_type, capture;
  int beats = 0, frames = 0;
  double source_start = 0, source_end = 0;
  std::vector<double> kinematic_beats, beat_anchors;  // clip frames
};

class MotionPack {
 public:
  // Throws "<dir>/index.json: problem" if the pack is missing or inconsistent (an fps outside
  // 1-1000, a skeleton that is not the dance hierarchy, a non-finite offset, a tag that is invalid
  // or appears twice, counts out of range), or "<dir>/clips_X.bin: problem" if a clip file's size
  // or checksum differs from the index's.
  static MotionPack load(const std::string& dir);
  // The same from the index's text; `read_file(name)` returns the bytes of a file of the pack
  // (the clip files the index lists), and errors name "<dir>/<file>" as load's do.
  static MotionPack parse(const std::string& dir, const std::string& index_text,
                          const std::function<std::string(const std::string& name)>& read_file);
  // The pack the repository ships: $CHOREO_PACK if set, else <source>/assets/pack.
  static std::string default_dir();

  std::vector<std::string> caus() const;  // tags with motion, sorted
  bool has(const std::string& tag) const { return info_.count(tag) > 0; }
  const CauInfo& info(const std::string& tag) const;  // throws std::out_of_range naming the tag
  const std::vector<NoMotion>& no_motion() const { return no_motion_; }
  // The clip on its own capture's skeleton (fps = pack fps).
  Motion clip(const std::string& tag) const;
  // The same clip retargeted to the pack's default skeleton (root path scaled by leg length).
  Motion clip_on_default_skeleton(const std::string& tag) const;
  const Skeleton& skeleton() const { return skeleton_; }
  double fps() const { return fps_; }

 private:
  std::string dir_;
  double fps_ = 80;
  int bits_ = 15;
  Skeleton skeleton_;
  std::map<std::string, Skeleton> capture_skeletons_;
  std::map<std::string, CauInfo> info_;
  std::map<std::string, std::pair<std::string, size_t>> where_;  // tag -> file, byte offset
  std::map<std::string, std::string> file_bytes_;               // file -> contents
  std::vector<NoMotion> no_motion_;
};

// Leg length (thigh + shank offsets) of a dance skeleton, mm.
double leg_length(const Skeleton& s);

}  // namespace choreo::motion
