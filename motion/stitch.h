// Stage 2 assembly: a CAU sequence + musical beat times -> one dance. Each CAU's clip is time-warped
// so its beat anchors land on its musical beats, root-aligned to the end of the previous clip
// (ground position and heading), concatenated, and each transition gap is filled by linear blending
// (blend.h). The transition windows are returned so an inpainting model can replace the blend.
//
// Timing: output frame i is at music time i / fps (frame 0 = the start of the music, so the BVH
// plays in sync with the song in Blender or the dance page); before the first CAU's first beat the
// first pose is held. That hold and every beat's span cost output frames that no input pays for,
// so both are bounded: the first beat at most kMaxLeadIn into the music, beats at most kMaxBeatGap
// apart (a song's intro lasts seconds to a few minutes; the slowest dance tempo is ~1.1 s a beat). CAU k spans beats B_k .. B_k + beats_k of the beat
// list, B_0 = 0, B_k+1 = B_k + beats_k, so the list needs sum(beats) + 1 times.
#pragma once
#include <string>
#include <vector>

#include "motion/motion_pack.h"

namespace choreo::motion {

constexpr double kMaxLeadIn = 600;   // s before the first beat: the first pose held that long
constexpr double kMaxBeatGap = 10;   // s between two beats a unit spans (6 bpm: a pause, not a tempo)

struct StitchOptions {
  int gap = 64;      // frames blended (or inpainted) around each boundary, centred on it
  int context = 64;  // frames of each neighbour in the inpainting window (ChoreoNet: 64 + 64 + 64)
  bool align_roots = true;
  // A CAU without motion in the pack (e.g. a Waltz unit whose capture is missing) holds the
  // previous pose for its beat count (from the pack's no-motion list) instead of failing.
  bool hold_missing = false;
};

struct TransitionWindow {
  int left_clip = 0, right_clip = 0;  // indices into the CAU sequence
  int boundary = 0;                   // first output frame of the right clip
  int gap_start = 0, gap_len = 0;     // frames replaced by the blend
  int window_start = 0, window_len = 0;  // gap plus up to `context` frames each side (clamped)
};

struct ClipPlacement {
  std::string tag;
  bool held = false;                   // a CAU without motion: the previous pose held
  int first_frame = 0, frames = 0;     // output frames
  std::vector<double> beat_frames;     // output frames the clip's beats fall on
};

struct StitchedDance {
  Motion motion;  // on the pack's default skeleton
  std::vector<ClipPlacement> clips;
  std::vector<TransitionWindow> transitions;
};

// Throws std::invalid_argument with a clear message for an invalid or unknown CAU tag, too few or
// unordered beats, a first beat beyond kMaxLeadIn or beats further apart than kMaxBeatGap, or beats
// so close together that a unit would get no output frame. Only the messages about the beats
// contain the word "beat".
StitchedDance stitch_dance(const MotionPack& pack, const std::vector<std::string>& caus, const std::vector<double>& beat_times,
                           const StitchOptions& opt = {});

}  // namespace choreo::motion
