// mir_eval's beat and onset metrics on hand-computed cases (worked out in the comments), and the
// greedy matcher against a brute-force maximum bipartite matching.
#include <catch2/catch.hpp>

#include <functional>
#include <random>

#include "audio/beat_eval.h"

using namespace choreo::audio;

TEST_CASE("beat eval: a hand-computed case (one late beat, one missing)") {
  const std::vector<double> ref{1, 2, 3, 4}, est{1.05, 2.1, 3.0, 5.0};
  // F: 1.05 and 3.0 lie within 70 ms -> P = R = 2/4.
  CHECK(beat_f_measure(ref, est) == Approx(0.5));
  // Cemgil: errors .05, .1, 0, 1 -> (e^-.78125 + e^-3.125 + 1 + e^-312.5) / ((4 + 4) / 2)
  CHECK(cemgil(ref, est).first == Approx((std::exp(-0.78125) + std::exp(-3.125) + 1.0) / 4.0));
  // P-score: trains at 10 ms, window round(.2 * 100) = 20 bins; 3 of 4 pairs within it.
  CHECK(p_score(ref, est) == Approx(0.75));
  // Continuity: the first three beats are in phase (< 17.5 %) and period; the fourth is not.
  const auto c = continuity(ref, est);
  CHECK(c[0] == Approx(0.75));  // CMLc
  CHECK(c[1] == Approx(0.75));  // CMLt
  CHECK(c[2] == Approx(0.75));  // AMLc (no other metrical level does better)
  CHECK(c[3] == Approx(0.75));  // AMLt
}

TEST_CASE("beat eval: double tempo counts only at the allowed metrical levels") {
  const std::vector<double> ref{1, 2, 3, 4, 5}, est{1, 1.5, 2, 2.5, 3, 3.5, 4, 4.5, 5};
  CHECK(beat_f_measure(ref, est) == Approx(10.0 / 14.0));  // P = 5/9, R = 1
  const auto cg = cemgil(ref, est);
  CHECK(cg.first == Approx(5.0 / 7.0));  // 5 perfect beats / ((9 + 5) / 2)
  CHECK(cg.second == Approx(1.0));        // the double variation equals est
  CHECK(p_score(ref, est) == Approx(5.0 / 9.0));
  const auto c = continuity(ref, est);
  CHECK(c[0] == 0.0);
  CHECK(c[1] == 0.0);
  CHECK(c[2] == Approx(1.0));
  CHECK(c[3] == Approx(1.0));
  const BeatScores s = evaluate_beats(ref, est);
  CHECK(s.aml_t == Approx(1.0));
  CHECK(s.cml_t == 0.0);
}

TEST_CASE("beat eval: variations, empty input, trimming") {
  const auto v = reference_variations({1, 2, 3});
  REQUIRE(v.size() == 5);
  CHECK(v[1] == std::vector<double>{1.5, 2.5});
  CHECK(v[2] == std::vector<double>{1, 1.5, 2, 2.5, 3});
  CHECK(v[3] == std::vector<double>{1, 3});
  CHECK(v[4] == std::vector<double>{2});
  const BeatScores e = evaluate_beats({}, {1, 2});
  CHECK(e.f_measure == 0.0);
  CHECK(e.cemgil == 0.0);
  CHECK(e.p_score == 0.0);
  CHECK(e.aml_t == 0.0);
  CHECK(evaluate_beats({1, 2, 3}, {1, 2, 3}).f_measure == Approx(1.0));
  CHECK(evaluate_beats({1, 2, 3}, {1, 2, 3}).cml_t == Approx(1.0));
  CHECK(trim_before({1, 5, 6}, 5) == std::vector<double>{5, 6});
}

TEST_CASE("onset eval: F, P, R at +-50 ms by hand") {
  const PRF s = evaluate_onsets({0.1, 0.5, 1.0}, {0.12, 0.56, 0.98, 1.5});  // 0.12 and 0.98 match
  CHECK(s.precision == Approx(0.5));
  CHECK(s.recall == Approx(2.0 / 3.0));
  CHECK(s.f_measure == Approx(2 * 0.5 * (2.0 / 3.0) / (0.5 + 2.0 / 3.0)));
  CHECK(evaluate_onsets({}, {1.0}).f_measure == 0.0);
}

TEST_CASE("matching: greedy in time order equals a maximum bipartite matching") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 2);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<double> ref(size_t(1 + trial % 9)), est(size_t(1 + (trial / 9) % 9));
    for (double& r : ref) r = std::round(u(rng) * 20) / 20;
    for (double& e : est) e = std::round(u(rng) * 20) / 20;
    std::sort(ref.begin(), ref.end());
    std::sort(est.begin(), est.end());
    const double w = 0.1 + 0.05 * (trial % 3);
    // Kuhn's augmenting paths.
    std::vector<int> owner(ref.size(), -1);
    std::function<bool(size_t, std::vector<char>&)> augment = [&](size_t e, std::vector<char>& seen) {
      for (size_t r = 0; r < ref.size(); ++r)
        if (std::abs(ref[r] - est[e]) <= w && !seen[r]) {
          seen[r] = 1;
          if (owner[r] < 0 || augment(size_t(owner[r]), seen)) {
            owner[r] = int(e);
            return true;
          }
        }
      return false;
    };
    int best = 0;
    for (size_t e = 0; e < est.size(); ++e) {
      std::vector<char> seen(ref.size(), 0);
      best += augment(e, seen);
    }
    REQUIRE(count_matches(ref, est, w) == best);
  }
}
