// A real capture with one marker taken away (its label renamed, in memory) still solves when the
// solver has a stand-in for that marker, with one report naming it; the others are refused by name.
// Prints, for every single marker dropped, the FK error of the solve against its own targets and
// against the intact capture's joint centres (the table in docs/motion.md).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "motion/c3d.h"
#include "motion/markers.h"
#include "motion/solver.h"
#include "tests/support/shared_data.h"

using namespace choreo::motion;

namespace {
// Mean over joints of the per-joint mean distance, and the worst joint's mean (mm).
std::pair<double, double> mean_and_worst(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b, int frames) {
  std::vector<double> per(kJointCount, 0.0);
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < kJointCount; ++j)
      per[static_cast<size_t>(j)] += (a[static_cast<size_t>(f) * kJointCount + j] - b[static_cast<size_t>(f) * kJointCount + j]).norm() / frames;
  double mean = 0, worst = 0;
  for (double v : per) {
    mean += v / kJointCount;
    worst = std::max(worst, v);
  }
  return {mean, worst};
}
}  // namespace

TEST_CASE("solver: a capture missing any one marker solves per segment or is refused by name (real data)") {
  const std::string path = choreo::test::shared_path("choreonet/raw_c3d/14.c3d");
  const C3dFile c3d = read_c3d(path);
  const SolvedCapture intact = solve_markers(extract_markers(c3d));
  const auto intact_fk = forward_kinematics_all(intact.motion);
  const int F = intact.motion.frames();
  const auto base = mean_and_worst(intact_fk, intact.centres.pos, F);
  std::printf("| dropped | FK vs own targets, mean (mm) | FK vs intact joint centres, mean / worst joint (mm) | rotation change, worst joint (deg) |\n"
              "|---|---|---|---|\n| none | %.1f | %.1f / %.1f | 0.0 |\n", base.first, base.first, base.second);
  int solved = 0;
  for (int m = 0; m < kMarkerCount; ++m) {
    const std::string name = marker_names()[static_cast<size_t>(m)];
    INFO("marker " << name);
    C3dFile c = c3d;
    for (auto& l : c.labels)
      if (l.size() >= name.size() && l.compare(l.size() - name.size(), name.size(), name) == 0 && l[l.size() - name.size() - 1] == ':') l += "_gone";
    if (!has_marker_substitute(m)) {
      CHECK_THROWS_WITH(extract_markers(c), Catch::Contains(path) && Catch::Contains(name));
      std::printf("| %s | refused (no stand-in) | | |\n", name.c_str());
      continue;
    }
    const MarkerData d = extract_markers(c);
    REQUIRE(d.absent == std::vector<int>{m});
    const SolvedCapture s = solve_markers(d);
    int reports = 0;
    for (const auto& g : s.long_gaps) reports += g.marker == name && g.filled_by.find("absent") != std::string::npos;
    CHECK(reports == 1);
    const auto fk = forward_kinematics_all(s.motion);
    const auto own = mean_and_worst(fk, s.centres.pos, F), vs_intact = mean_and_worst(fk, intact.centres.pos, F);
    // How far the solved global joint orientations turn from the intact solve's (mean over frames).
    std::vector<double> turn(kJointCount, 0.0);
    for (int f = 0; f < F; f += 5) {
      const auto a = global_rotations(s.motion, f), b = global_rotations(intact.motion, f);
      for (int j = 0; j < kJointCount; ++j) turn[static_cast<size_t>(j)] += a[static_cast<size_t>(j)].angularDistance(b[static_cast<size_t>(j)]) * 180 / M_PI / ((F + 4) / 5);
    }
    const double worst_turn = *std::max_element(turn.begin(), turn.end());
    std::printf("| %s | %.1f | %.1f / %.1f | %.1f |\n", name.c_str(), own.first, vs_intact.first, vs_intact.second, worst_turn);
    // The solve stays as tight as the intact one's bound (solver tests: under 20 mm over all joints),
    // and the dance it describes stays near the intact capture's.
    CHECK(own.first < 20);
    CHECK(vs_intact.first < 30);
    CHECK(vs_intact.second < 80);
    ++solved;
  }
  CHECK(solved == 31);
  // Two markers of one stand-in are refused, naming both.
  C3dFile c = c3d;
  for (auto& l : c.labels)
    if (l.size() > 4 && (l.compare(l.size() - 4, 4, "RFIN") == 0 || l.compare(l.size() - 4, 4, "RWRA") == 0)) l += "_gone";
  CHECK_THROWS_WITH(extract_markers(c), Catch::Contains("RWRA"));
}
