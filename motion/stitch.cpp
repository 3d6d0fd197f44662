// Stage 2 assembly: see stitch.h.
#include "motion/stitch.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "motion/blend.h"
#include "motion/quat.h"
#include "motion/root_align.h"
#include "motion/time_warp.h"

namespace choreo::motion {

StitchedDance stitch_dance(const MotionPack& pack, const std::vector<std::string>& caus, const std::vector<double>& beats,
                           const StitchOptions& opt) {
  if (caus.empty()) throw std::invalid_argument("the CAU sequence is empty");
  if (opt.gap < 0 || opt.context < 0) throw std::invalid_argument("gap and context must be >= 0");
  // Beat count of each unit; units without motion are held (if allowed) for their csv beat count.
  std::vector<int> unit_beats;
  std::string first_with_motion;
  for (const auto& t : caus) {
    check_cau_tag(t);  // invalid_argument naming the tag: it goes into file names and JSON
    if (pack.has(t)) {
      unit_beats.push_back(pack.info(t).beats);
      if (first_with_motion.empty()) first_with_motion = t;
      continue;
    }
    int b = 0;
    for (const auto& n : pack.no_motion())
      if (n.tag == t) b = n.beats;
    if (!opt.hold_missing || b <= 0) throw std::invalid_argument("CAU '" + t + "' has no motion in the pack");
    unit_beats.push_back(b);
  }
  if (first_with_motion.empty()) throw std::invalid_argument("no CAU of the sequence has motion in the pack");
  int need = 1;
  for (int b : unit_beats) need += b;
  if (static_cast<int>(beats.size()) < need)
    throw std::invalid_argument("the CAU sequence spans " + std::to_string(need - 1) + " beats and needs " + std::to_string(need) +
                                " beat times, but only " + std::to_string(beats.size()) + " were given");
  for (size_t i = 0; i < beats.size(); ++i) {
    if (!std::isfinite(beats[i]) || beats[i] < 0 || beats[i] > 36000)
      throw std::invalid_argument("beat time " + std::to_string(i + 1) + " is negative, not a number or beyond 10 hours");
    if (i > 0 && !(beats[i] > beats[i - 1])) throw std::invalid_argument("beat times must increase (beat " + std::to_string(i + 1) + ")");
  }
  char buf[256];
  if (beats[0] > kMaxLeadIn) {
    std::snprintf(buf, sizeof buf, "beat 1 is at %.3f s: the first pose would be held %.1f minutes before the dance starts (at most %.0f minutes)",
                  beats[0], beats[0] / 60, kMaxLeadIn / 60);
    throw std::invalid_argument(std::string(buf) + "; frame 0 is the music's start, so shift the beat times to start near 0");
  }
  for (int i = 1; i < need; ++i)
    if (beats[static_cast<size_t>(i)] - beats[static_cast<size_t>(i - 1)] > kMaxBeatGap) {
      std::snprintf(buf, sizeof buf, "beats %d and %d are %.3f s apart (%.3f s to %.3f s), more than %.0f s: a pause, not a tempo to dance to",
                    i, i + 1, beats[static_cast<size_t>(i)] - beats[static_cast<size_t>(i - 1)], beats[static_cast<size_t>(i - 1)],
                    beats[static_cast<size_t>(i)], kMaxBeatGap);
      throw std::invalid_argument(buf);
    }
  const double fps = pack.fps();
  StitchedDance out;
  Motion& m = out.motion;
  m.skeleton = pack.skeleton();
  m.fps = fps;
  int b0 = 0;
  std::vector<Motion> parts;
  for (size_t k = 0; k < caus.size(); ++k) {
    const int nb = unit_beats[k];
    const std::vector<double> targets(beats.begin() + b0, beats.begin() + b0 + nb + 1);
    const int first = k == 0 ? 0 : static_cast<int>(std::lround(targets.front() * fps));
    const int last = static_cast<int>(std::lround(targets.back() * fps));  // exclusive, except for the final clip
    const int end = k + 1 == caus.size() ? last + 1 : last;
    // A unit whose beats fall within one output frame would get no frames. Refused rather than
    // stretched to one frame: that would push every later unit off its beats.
    if (end - first < 1) {
      char span[96];
      std::snprintf(span, sizeof span, "%.3f s to %.3f s", targets.front(), targets.back());
      throw std::invalid_argument("CAU " + std::to_string(k + 1) + " (" + caus[k] + ") falls on beats " + std::to_string(b0 + 1) + ".." +
                                  std::to_string(b0 + nb + 1) + " (" + span + "), less than one frame at " +
                                  std::to_string(static_cast<int>(fps)) + " fps: the beats are too close together");
    }
    const bool held = !pack.has(caus[k]);
    Motion warped;
    if (!held) {
      const CauInfo& info = pack.info(caus[k]);
      warped = time_warp(pack.clip_on_default_skeleton(caus[k]), info.beat_anchors, targets, fps, first / fps, end - first);
    } else {
      // Hold the previous pose (or, at the start, the first pose of the first unit with motion).
      const Motion src = parts.empty() ? pack.clip_on_default_skeleton(first_with_motion) : parts.back();
      const int at = parts.empty() ? 0 : src.frames() - 1;
      warped.skeleton = src.skeleton;
      warped.fps = fps;
      warped.resize(end - first);
      for (int f = 0; f < warped.frames(); ++f) {
        warped.root_pos[static_cast<size_t>(f)] = src.root_pos[static_cast<size_t>(at)];
        for (int j = 0; j < warped.joints(); ++j) warped.q(f, j) = src.q(at, j);
      }
    }
    if (opt.align_roots) {
      if (k == 0) align_root(warped, Eigen::Vector2d::Zero(), heading(warped.q(0, 0)));
      else align_root_to(warped, parts.back(), parts.back().frames() - 1);  // start where the previous clip ends
    }
    ClipPlacement pl;
    pl.tag = caus[k];
    pl.held = held;
    pl.first_frame = first;
    pl.frames = warped.frames();
    for (double t : targets) pl.beat_frames.push_back(t * fps);
    out.clips.push_back(pl);
    parts.push_back(std::move(warped));
    b0 += nb;
  }
  int total = 0;
  for (const auto& p : parts) total += p.frames();
  m.resize(total);
  int at = 0;
  for (const auto& p : parts) {
    for (int f = 0; f < p.frames(); ++f, ++at) {
      m.root_pos[static_cast<size_t>(at)] = p.root_pos[static_cast<size_t>(f)];
      for (int j = 0; j < m.joints(); ++j) m.q(at, j) = at > 0 ? align_sign(p.q(f, j), m.q(at - 1, j)) : p.q(f, j);
    }
  }
  // Transition gaps, centred on each boundary, kept inside both neighbours' own frames.
  for (size_t k = 1; k < parts.size(); ++k) {
    const ClipPlacement& L = out.clips[k - 1];
    const ClipPlacement& R = out.clips[k];
    const int boundary = R.first_frame;
    const int left_room = boundary - L.first_frame - 1, right_room = R.frames - 1;
    int half_l = std::min(opt.gap / 2, left_room / 2), half_r = std::min(opt.gap - opt.gap / 2, right_room / 2);
    if (half_l + half_r <= 0) continue;
    TransitionWindow w;
    w.left_clip = static_cast<int>(k - 1);
    w.right_clip = static_cast<int>(k);
    w.boundary = boundary;
    w.gap_start = boundary - half_l;
    w.gap_len = half_l + half_r;
    w.window_start = std::max(0, w.gap_start - opt.context);
    w.window_len = std::min(m.frames(), w.gap_start + w.gap_len + opt.context) - w.window_start;
    blend_linear(m, w.gap_start, w.gap_len);
    out.transitions.push_back(w);
  }
  return out;
}

}  // namespace choreo::motion
