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

// Picks the required markers from `c3d`. Throws "<file>: missing required markers: A, B" if any
// label is absent, and "<file>: marker X is never seen" if a marker has no valid frame at all.
// Points at exactly (0,0,0) count as unseen (some exporters write gaps that way). Throws "<file>:
// only N% of the marker samples ... hold data" when fewer than kMinMarkerCoverage of them are seen.
MarkerData extract_markers(const C3dFile& c3d);

// Fills every unseen entry in place; returns the long gaps (longer than max_short_gap).
std::vector<GapReport> fill_gaps(MarkerData& m, const GapFillOptions& opt = {});

}  // namespace choreo::motion
