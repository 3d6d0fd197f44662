// The ChoreoNet marker set (Vicon Plug-in-Gait-style, 41 markers) and its gap filling: picks the
// required markers out of a C3D file by label (any "subject:" prefix is dropped), fills short gaps
// by cubic interpolation, fills long gaps from the rigid cluster of markers on the same body segment
// when it can (else linearly) and reports every long gap.
//
// Dims: F = frames, M = required markers (41). Positions in mm, capture (lab) frame, Z up.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Core>

#include "motion/c3d.h"

namespace choreo::motion {

// Index of each marker the solver uses, in the order of marker_names().
enum Marker : int {
  LFHD, RFHD, LBHD, RBHD, C7, T10, CLAV, STRN, RBAC, LSHO, LUPA, LELB, LFRM, LWRA, LWRB, LFIN,
  RSHO, RUPA, RELB, RFRM, RWRA, RWRB, RFIN, LFWT, RFWT, LBWT, RBWT, LTHI, LKNE, LSHN, LANK, LHEE,
  LTOE, LMT5, RTHI, RKNE, RSHN, RANK, RHEE, RTOE, RMT5, kMarkerCount
};
const std::vector<std::string>& marker_names();  // [M] "LFHD", ...

struct GapReport {
  std::string marker;
  int first = 0, last = 0;   // frames of the gap, inclusive
  std::string filled_by;     // "rigid cluster" or "linear" or "hold"
};

struct MarkerData {
  int frames = 0;                          // F
  double rate_hz = 0;
  std::vector<Eigen::Vector3d> pos;        // [F*M] mm, every entry finite after fill_gaps
  std::vector<unsigned char> seen;         // [F*M] 1 where the capture measured the marker
  std::vector<int> absent;                 // markers the capture lacks entirely (see substitute_absent_markers)
  bool is_absent(int m) const;
  const Eigen::Vector3d& at(int f, int m) const { return pos[static_cast<size_t>(f) * kMarkerCount + m]; }
  Eigen::Vector3d& at(int f, int m) { return pos[static_cast<size_t>(f) * kMarkerCount + m]; }
  bool was_seen(int f, int m) const { return seen[static_cast<size_t>(f) * kMarkerCount + m] != 0; }
};

struct GapFillOptions {
  int max_short_gap = 40;  // frames (0.5 s at 80 fps): longer gaps are reported
  double spike_mm = 100;   // reject_spikes: distance from the running median that marks a glitch
  int spike_half_window = 3;
  double long_spike_mm = 250;     // second pass: a longer window, a looser threshold
  int long_spike_half_window = 10;  // 7 frames: a fast arc (5 m/s at 0.6 m radius) bends < 30 mm off its median
};

// Marks as unseen every sample that sits more than spike_mm from its marker's running median
// (labelling glitches: swapped or ghost markers), then the same with the long window/threshold. Returns the number of samples rejected.
int reject_spikes(MarkerData& m, const GapFillOptions& opt = {});

// Below this fraction of measured (frame, marker) samples a capture is refused as empty: real
// captures hold over 99 %.
constexpr double kMinMarkerCoverage = 0.5;

// Picks the required markers from `c3d`. A marker whose label is absent or that is never seen is
// listed in MarkerData::absent when the solver can do without it (has_marker_substitute, and no
// other absent marker feeds its substitute); otherwise this throws "<file>: missing required
// markers: A, B" (absent labels) or "<file>: marker X is missing in every frame".
// Points at exactly (0,0,0) count as unseen (some exporters write gaps that way). Throws "<file>:
// only N% of the marker samples ... hold data" when fewer than kMinMarkerCoverage of them are seen.
MarkerData extract_markers(const C3dFile& c3d);

// Fills every unseen entry of the markers that are not absent in place; returns the long gaps
// (longer than max_short_gap).
std::vector<GapReport> fill_gaps(MarkerData& m, const GapFillOptions& opt = {});

// Degrading per segment when a capture lacks a marker entirely: each marker below has a stand-in
// built, frame by frame, from the markers of its own segment (or the body's symmetry), so that
// segment keeps a frame and the rest of the solve is untouched:
//   head, pelvis and thorax markers: the fourth corner of the parallelogram of the other three;
//   a shoulder: the other shoulder mirrored in the thorax's mid-plane;
//   a finger: 80 mm beyond the wrist along the forearm (elbow to wrist): the hand keeps its wrist
//     bar and takes the forearm's direction;
//   a thigh or shank wand: a point 60 mm lateral to the segment's midpoint;
//   a toe or 5th metatarsal marker: the other one moved by this marker set's typical offset along
//     the foot (heel to the other marker); a heel marker: behind, medial to and below the ankle;
//   the upper-arm and forearm wands and RBAC are not used by the solver: nothing to stand in for.
// The elbow, wrist, knee and ankle markers define joint centres and have no stand-in.
bool has_marker_substitute(int marker);
// Writes the stand-ins of every absent marker (after fill_gaps: they use filled neighbours) and
// returns one report per absent marker naming it and how it was replaced.
std::vector<GapReport> substitute_absent_markers(MarkerData& m);

}  // namespace choreo::motion
