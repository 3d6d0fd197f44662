// DBN bar-pointer beat tracker (see dbn_beats.h).
#include "audio/dbn_beats.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace choreo::audio {

DbnBeatTracker::DbnBeatTracker(const DbnBeatOptions& opt) : opt_(opt) {
  if (!(opt.min_bpm > 0 && opt.max_bpm > opt.min_bpm)) throw std::invalid_argument("DbnBeatTracker: need 0 < min_bpm < max_bpm");
  const int lo = int(std::round(60.0 * opt.fps / opt.max_bpm)), hi = int(std::round(60.0 * opt.fps / opt.min_bpm));
  if (lo < 1 || hi - lo + 1 > 255) throw std::invalid_argument("DbnBeatTracker: tempo range gives an unsupported number of intervals");
  for (int i = lo; i <= hi; ++i) {
    intervals_.push_back(i);
    // madmom: a state is a beat state if its position / interval < 1 / observation_lambda.
    int nb = 0;
    while (double(nb) / i < 1.0 / opt.observation_lambda) ++nb;
    beat_positions_.push_back(nb);
    num_states_ += i;
    double lp = 0.0;
    if (opt.prior_bpm > 0) {
      const double z = std::log2(60.0 * opt.fps / i / opt.prior_bpm) / opt.prior_octaves;
      lp = -opt.prior_weight * 0.5 * z * z * i;  // per frame, times the frames of one beat
    }
    beat_prior_.push_back(float(lp));
  }
  const int I = int(intervals_.size());
  from_.assign(size_t(I), {});
  const double cutoff = std::numeric_limits<double>::epsilon();
  for (int i = 0; i < I; ++i) {  // row i: from interval i to every j, normalised
    std::vector<double> p(static_cast<size_t>(I));
    double sum = 0;
    for (int j = 0; j < I; ++j) {
      const double v = std::exp(-opt.transition_lambda * std::abs(double(intervals_[size_t(j)]) / intervals_[size_t(i)] - 1.0));
      p[size_t(j)] = v > cutoff ? v : 0.0;
      sum += p[size_t(j)];
    }
    for (int j = 0; j < I; ++j)
      if (p[size_t(j)] > 0) from_[size_t(j)].push_back({i, float(std::log(p[size_t(j)] / sum))});
  }
}

std::vector<double> DbnBeatTracker::track(const std::vector<float>& act) const {
  // Frames to decode: from the first to the last activation reaching the threshold.
  long first = -1, last = -1;
  for (long t = 0; t < long(act.size()); ++t)
    if (act[size_t(t)] >= opt_.threshold) {
      if (first < 0) first = t;
      last = t;
    }
  if (first < 0 || last <= first) return {};
  const long T = last - first + 1;
  const int I = int(intervals_.size());
  std::vector<int> offset(static_cast<size_t>(I));  // [I] first state of each interval
  for (int i = 0, o = 0; i < I; ++i) {
    offset[size_t(i)] = o;
    o += intervals_[size_t(i)];
  }
  const float eps = float(opt_.activation_floor);
  const float inv_rest = float(1.0 / (opt_.observation_lambda - 1.0));
  std::vector<float> cur(static_cast<size_t>(num_states_)), prev(static_cast<size_t>(num_states_));  // [S] log scores
  std::vector<std::uint8_t> back(size_t(T) * size_t(I));                   // [T][I] best predecessor interval
  std::vector<float> at_end(static_cast<size_t>(I));                                    // [I] score of (i, i-1) at t-1

  auto obs = [&](long t, float& lb, float& ln) {
    const float a = std::clamp(act[size_t(first + t)], eps, 1.f - eps);
    lb = std::log(a);
    ln = std::log((1.f - a) * inv_rest);
  };
  {
    float lb, ln;
    obs(0, lb, ln);
    const float init = -std::log(float(num_states_));
    for (int i = 0; i < I; ++i)
      for (int p = 0; p < intervals_[size_t(i)]; ++p)
        prev[size_t(offset[size_t(i)] + p)] = init + beat_prior_[size_t(i)] + (p < beat_positions_[size_t(i)] ? lb : ln);
  }
  for (long t = 1; t < T; ++t) {
    float lb, ln;
    obs(t, lb, ln);
    for (int i = 0; i < I; ++i) at_end[size_t(i)] = prev[size_t(offset[size_t(i)] + intervals_[size_t(i)] - 1)];
    float best_all = -std::numeric_limits<float>::infinity();
    std::uint8_t* bp = &back[size_t(t) * size_t(I)];
    for (int j = 0; j < I; ++j) {
      const int n = intervals_[size_t(j)], nb = beat_positions_[size_t(j)];
      const float* src = &prev[size_t(offset[size_t(j)])];
      float* dst = &cur[size_t(offset[size_t(j)])];
      // position 0: enter from the end of any nearby tempo
      float best = -std::numeric_limits<float>::infinity();
      int arg = j;
      for (const auto& [i, lp] : from_[size_t(j)]) {
        const float v = at_end[size_t(i)] + lp;
        if (v > best) {
          best = v;
          arg = i;
        }
      }
      bp[j] = std::uint8_t(arg);
      dst[0] = best + lb + beat_prior_[size_t(j)];
      for (int p = 1; p < nb; ++p) dst[p] = src[p - 1] + lb;
      for (int p = std::max(1, nb); p < n; ++p) dst[p] = src[p - 1] + ln;
      for (int p = 0; p < n; ++p) best_all = std::max(best_all, dst[p]);
    }
    for (float& v : cur) v -= best_all;  // renormalise: keeps float precision over long songs
    std::swap(cur, prev);
  }
  // Best final state, then walk back.
  int si = 0, sp = 0;
  {
    float best = -std::numeric_limits<float>::infinity();
    for (int i = 0; i < I; ++i)
      for (int p = 0; p < intervals_[size_t(i)]; ++p)
        if (prev[size_t(offset[size_t(i)] + p)] > best) {
          best = prev[size_t(offset[size_t(i)] + p)];
          si = i;
          sp = p;
        }
  }
  std::vector<std::uint8_t> is_beat(static_cast<size_t>(T));  // [T] path is in a beat state
  for (long t = T - 1; t >= 0; --t) {
    is_beat[size_t(t)] = sp < beat_positions_[size_t(si)];
    if (t == 0) break;
    if (sp > 0) {
      --sp;
    } else {
      si = back[size_t(t) * size_t(I) + size_t(si)];
      sp = intervals_[size_t(si)] - 1;
    }
  }
  std::vector<double> beats;
  for (long t = 0; t < T;) {
    if (!is_beat[size_t(t)]) {
      ++t;
      continue;
    }
    long end = t;
    while (end < T && is_beat[size_t(end)]) ++end;
    long peak = t;
    if (opt_.correct) {
      for (long k = t; k < end; ++k)
        if (act[size_t(first + k)] > act[size_t(first + peak)]) peak = k;
    }
    beats.push_back(double(first + peak) / opt_.fps);
    t = end;
  }
  return beats;
}

double tempo_from_beats(const std::vector<double>& beats) {
  if (beats.size() < 2) return 0.0;
  std::vector<double> ibi;
  for (size_t i = 1; i < beats.size(); ++i) ibi.push_back(beats[i] - beats[i - 1]);
  std::vector<double> sorted(ibi);
  std::sort(sorted.begin(), sorted.end());
  const size_t m = sorted.size() / 2;
  const double med = sorted.size() % 2 ? sorted[m] : 0.5 * (sorted[m - 1] + sorted[m]);
  if (!(med > 0)) return 0.0;
  // Beats sit on 10 ms frames, so one interval is quantised; the mean of the intervals near the
  // median (skipped or doubled beats excluded) resolves the tempo finer than one frame.
  double sum = 0;
  int n = 0;
  for (double v : ibi)
    if (v > 0.8 * med && v < 1.25 * med) {
      sum += v;
      ++n;
    }
  return n ? 60.0 * n / sum : 60.0 / med;
}

}  // namespace choreo::audio
