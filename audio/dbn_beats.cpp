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
    beat_prior_.push_back(lp);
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
      if (p[size_t(j)] > 0) from_[size_t(j)].push_back({i, std::log(p[size_t(j)] / sum)});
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
  // Observation log-likelihoods (computed in float, as madmom does) and their prefix sums in double:
  // beat_sum[x] = sum of lb(s) over s < x, rest_sum likewise for ln.
  const float eps = float(opt_.activation_floor);
  const float inv_rest = float(1.0 / (opt_.observation_lambda - 1.0));
  std::vector<double> beat_sum(size_t(T) + 1, 0.0), rest_sum(size_t(T) + 1, 0.0);  // [T+1]
  for (long t = 0; t < T; ++t) {
    const float a = std::clamp(act[size_t(first + t)], eps, 1.f - eps);
    beat_sum[size_t(t) + 1] = beat_sum[size_t(t)] + double(std::log(a));
    rest_sum[size_t(t) + 1] = rest_sum[size_t(t)] + double(std::log((1.f - a) * inv_rest));
  }
  auto obs = [&](long t, bool beat) {
    const std::vector<double>& sum = beat ? beat_sum : rest_sum;
    return sum[size_t(t) + 1] - sum[size_t(t)];
  };
  // Inside a beat a state has one predecessor, so a path at position q0 at frame t0 is at q0 + k at
  // frame t0 + k: its score only adds observations, a difference of prefix sums. walk() is that sum
  // over frames t0+1 .. t1 for interval i (beat states while the position is below beat_positions).
  auto walk = [&](int i, long t0, int q0, long t1) {
    const long beats = std::clamp<long>(beat_positions_[size_t(i)] - 1 - q0, 0, t1 - t0);
    return (beat_sum[size_t(t0 + beats) + 1] - beat_sum[size_t(t0) + 1]) +
           (rest_sum[size_t(t1) + 1] - rest_sum[size_t(t0 + beats) + 1]);
  };
  // So the Viterbi only forms, each frame, the scores of the beat-boundary states: entry[i] holds
  // the score of (i, 0) at each of the last intervals_[i] frames (a ring, frame t in slot t mod
  // interval), and any other state's score is an entry plus a walk. At frame 0 every state starts
  // from the uniform initial distribution (`start`).
  const double init = -std::log(double(num_states_));
  auto start = [&](int i, int q) { return init + beat_prior_[size_t(i)] + obs(0, q < beat_positions_[size_t(i)]); };
  std::vector<double> entry(static_cast<size_t>(num_states_));  // [S] rings, one per interval
  auto score = [&](int i, int p, long t) {  // the Viterbi score of state (i, p) at frame t
    const int n = intervals_[size_t(i)];
    if (t >= p) return entry[size_t(offset[size_t(i)] + int((t - p) % n))] + walk(i, t - p, 0, t);
    return start(i, int(p - t)) + walk(i, 0, int(p - t), t);
  };
  for (int i = 0; i < I; ++i) entry[size_t(offset[size_t(i)])] = start(i, 0);
  std::vector<std::uint8_t> back(size_t(T) * size_t(I));  // [T][I] best predecessor interval
  std::vector<double> at_end(static_cast<size_t>(I));     // [I] score of (i, i-1) at t-1
  for (long t = 1; t < T; ++t) {
    for (int i = 0; i < I; ++i) at_end[size_t(i)] = score(i, intervals_[size_t(i)] - 1, t - 1);
    const double lb = obs(t, true);
    std::uint8_t* bp = &back[size_t(t) * size_t(I)];
    for (int j = 0; j < I; ++j) {
      // position 0: enter from the end of any nearby tempo
      double best = -std::numeric_limits<double>::infinity();
      int arg = j;
      for (const auto& [i, lp] : from_[size_t(j)]) {
        const double v = at_end[size_t(i)] + lp;
        if (v > best) {
          best = v;
          arg = i;
        }
      }
      bp[j] = std::uint8_t(arg);
      // Frame t's slot held frame t - interval, whose last use was at_end above.
      entry[size_t(offset[size_t(j)] + int(t % intervals_[size_t(j)]))] = best + lb + beat_prior_[size_t(j)];
    }
  }
  // Best final state, then walk back.
  int si = 0, sp = 0;
  {
    double best = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < I; ++i)
      for (int p = 0; p < intervals_[size_t(i)]; ++p) {
        const double v = score(i, p, T - 1);
        if (v > best) {
          best = v;
          si = i;
          sp = p;
        }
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
