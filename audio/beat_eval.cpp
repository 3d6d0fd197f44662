// mir_eval-compatible beat and onset metrics (see beat_eval.h).
#include "audio/beat_eval.h"

#include "audio/times_io.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>

namespace choreo::audio {

int count_matches(const std::vector<double>& ref, const std::vector<double>& est, double window) {
  // Both sorted. Walk the estimates in time order; each takes the earliest free reference in reach.
  int matches = 0;
  size_t r = 0;
  for (double e : est) {
    while (r < ref.size() && ref[r] < e && std::abs(ref[r] - e) > window) ++r;  // same test as the match
    if (r < ref.size() && std::abs(ref[r] - e) <= window) {
      ++matches;
      ++r;
    }
  }
  return matches;
}

PRF match_prf(const std::vector<double>& ref, const std::vector<double>& est, double window) {
  PRF s;
  if (ref.empty() || est.empty()) return s;
  const double m = count_matches(ref, est, window);
  s.precision = m / est.size();
  s.recall = m / ref.size();
  s.f_measure = s.precision + s.recall > 0 ? 2 * s.precision * s.recall / (s.precision + s.recall) : 0.0;
  return s;
}

double beat_f_measure(const std::vector<double>& ref, const std::vector<double>& est, double window) {
  return match_prf(ref, est, window).f_measure;
}

std::vector<std::vector<double>> reference_variations(const std::vector<double>& ref) {
  // double: the beats with their midpoints interleaved (np.interp at half indices), 2n - 1 values
  std::vector<double> dbl;
  for (size_t i = 0; i < ref.size(); ++i) {
    dbl.push_back(ref[i]);
    if (i + 1 < ref.size()) dbl.push_back(0.5 * (ref[i] + ref[i + 1]));
  }
  std::vector<double> off, half_odd, half_even;
  for (size_t i = 1; i < dbl.size(); i += 2) off.push_back(dbl[i]);
  for (size_t i = 0; i < ref.size(); i += 2) half_odd.push_back(ref[i]);
  for (size_t i = 1; i < ref.size(); i += 2) half_even.push_back(ref[i]);
  return {ref, off, dbl, half_odd, half_even};
}

std::pair<double, double> cemgil(const std::vector<double>& ref, const std::vector<double>& est, double sigma) {
  if (ref.empty() || est.empty()) return {0.0, 0.0};
  std::vector<double> acc;
  for (const auto& r : reference_variations(ref)) {
    double a = 0;
    for (double b : r) {
      double d = std::numeric_limits<double>::infinity();
      for (double e : est) d = std::min(d, std::abs(b - e));
      a += std::exp(-d * d / (2 * sigma * sigma));
    }
    acc.push_back(a / (0.5 * double(est.size() + r.size())));
  }
  return {acc[0], *std::max_element(acc.begin(), acc.end())};
}

double p_score(const std::vector<double>& ref_in, const std::vector<double>& est_in, double threshold) {
  if (ref_in.size() <= 1 || est_in.size() <= 1) return 0.0;
  // 10 ms impulse trains, both shifted so the earliest event is at 0 (indices = ceil(t * 100)).
  // Indices stay in double (whole numbers, exact below 2^53): no time can overflow them.
  const double offset = std::min(ref_in.front(), est_in.front());
  auto train = [&](const std::vector<double>& t) {
    std::vector<double> idx;
    for (double v : t) idx.push_back(std::ceil((v - offset) * 100.0));
    idx.erase(std::unique(idx.begin(), idx.end()), idx.end());  // an impulse train holds 1s, not counts
    return idx;
  };
  const std::vector<double> r = train(ref_in), e = train(est_in);
  std::vector<double> intervals;
  for (size_t i = 1; i < r.size(); ++i) intervals.push_back(r[i] - r[i - 1]);
  double median = 0;
  if (!intervals.empty()) {
    std::sort(intervals.begin(), intervals.end());
    const size_t m = intervals.size() / 2;
    median = intervals.size() % 2 ? intervals[m] : 0.5 * (intervals[m - 1] + intervals[m]);
  }
  const double win = std::nearbyint(threshold * median);  // numpy rounds half to even
  // Sum of the cross-correlation over lags -win..win = pairs with |e - r| <= win.
  double pairs = 0;
  size_t lo = 0;
  for (double ev : e) {
    while (lo < r.size() && r[lo] < ev - win) ++lo;
    for (size_t k = lo; k < r.size() && r[k] <= ev + win; ++k) pairs += 1;
  }
  return pairs / double(std::max(ref_in.size(), est_in.size()));
}

std::vector<double> continuity(const std::vector<double>& ref_in, const std::vector<double>& est, double phase_thr,
                               double period_thr) {
  if (ref_in.size() <= 1 || est.size() <= 1) return {0, 0, 0, 0};
  std::vector<double> cont, total;
  for (const auto& ref : reference_variations(ref_in)) {
    if (ref.size() < 2) {  // a half-tempo variation of a very short reference: no interval to compare
      cont.push_back(0);
      total.push_back(0);
      continue;
    }
    const size_t n = std::max(ref.size(), est.size());
    std::vector<char> used(ref.size(), 0), success(n, 0);
    for (size_t m = 0; m < est.size(); ++m) {
      size_t nearest = 0;
      double best = std::numeric_limits<double>::infinity();
      for (size_t k = 0; k < ref.size(); ++k)
        if (std::abs(est[m] - ref[k]) < best) {
          best = std::abs(est[m] - ref[k]);
          nearest = k;
        }
      if (used[nearest]) continue;
      double phase, period;
      if (m == 0 || nearest == 0) {
        const double ref_iv = nearest + 1 < ref.size() ? ref[nearest + 1] - ref[nearest] : ref[nearest] - ref[nearest - 1];
        const double est_iv = m + 1 < est.size() ? est[m + 1] - est[m] : est[m] - est[m - 1];
        phase = ref_iv == 0 ? INFINITY : std::abs(best / ref_iv);
        period = ref_iv == 0 ? INFINITY : std::abs(1 - est_iv / ref_iv);
      } else {
        const double ref_iv = ref[nearest] - ref[nearest - 1];
        const double est_iv = est[m] - est[m - 1];
        phase = std::abs(best / ref_iv);
        period = std::abs(1 - est_iv / ref_iv);
      }
      if (phase < phase_thr && period < period_thr) {
        used[nearest] = 1;
        success[m] = 1;
      }
    }
    // Longest run of successes, and the total, both over max(#ref, #est).
    size_t run = 0, longest = 0, count = 0;
    for (size_t m = 0; m < n; ++m) {
      run = success[m] ? run + 1 : 0;
      longest = std::max(longest, run);
      count += success[m];
    }
    cont.push_back(double(longest) / n);
    total.push_back(double(count) / n);
  }
  return {cont[0], total[0], *std::max_element(cont.begin(), cont.end()), *std::max_element(total.begin(), total.end())};
}

void check_event_times(const std::vector<double>& t, const std::string& what) {
  for (size_t i = 0; i < t.size(); ++i) {
    if (!(t[i] >= 0 && t[i] <= kMaxEventTime))
      throw std::invalid_argument(what + " time " + std::to_string(i + 1) + " (" + std::to_string(t[i]) + " s) is not within 0 s to 24 hours");
    if (i > 0 && !(t[i] > t[i - 1])) throw std::invalid_argument(what + " time " + std::to_string(i + 1) + " does not come after the previous one");
  }
}

BeatScores evaluate_beats(const std::vector<double>& ref, const std::vector<double>& est) {
  check_event_times(ref, "reference");
  check_event_times(est, "estimated");
  BeatScores s;
  s.f_measure = beat_f_measure(ref, est);
  std::tie(s.cemgil, s.cemgil_best) = cemgil(ref, est);
  s.p_score = p_score(ref, est);
  const auto c = continuity(ref, est);
  s.cml_c = c[0];
  s.cml_t = c[1];
  s.aml_c = c[2];
  s.aml_t = c[3];
  return s;
}

std::vector<double> trim_before(const std::vector<double>& t, double min_time) {
  std::vector<double> out;
  for (double v : t)
    if (v >= min_time) out.push_back(v);
  return out;
}

PRF evaluate_onsets(const std::vector<double>& ref, const std::vector<double>& est, double window) {
  check_event_times(ref, "reference");
  check_event_times(est, "estimated");
  return match_prf(ref, est, window);
}

}  // namespace choreo::audio
