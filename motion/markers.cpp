// Marker extraction and gap filling: see markers.h.
#include "motion/markers.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace choreo::motion {

const std::vector<std::string>& marker_names() {
  static const std::vector<std::string> n = {
      "LFHD", "RFHD", "LBHD", "RBHD", "C7",   "T10",  "CLAV", "STRN", "RBAC", "LSHO", "LUPA",
      "LELB", "LFRM", "LWRA", "LWRB", "LFIN", "RSHO", "RUPA", "RELB", "RFRM", "RWRA", "RWRB",
      "RFIN", "LFWT", "RFWT", "LBWT", "RBWT", "LTHI", "LKNE", "LSHN", "LANK", "LHEE", "LTOE",
      "LMT5", "RTHI", "RKNE", "RSHN", "RANK", "RHEE", "RTOE", "RMT5"};
  return n;
}

namespace {

std::string strip_prefix(const std::string& label) {
  auto colon = label.rfind(':');
  return colon == std::string::npos ? label : label.substr(colon + 1);
}

// Markers that move (nearly) rigidly together: used to rebuild a marker across a long gap.
const std::vector<std::vector<int>>& clusters() {
  static const std::vector<std::vector<int>> c = {
      {LFHD, RFHD, LBHD, RBHD},           {C7, T10, CLAV, STRN, RBAC},
      {LFWT, RFWT, LBWT, RBWT},           {LSHO, LUPA, LELB},
      {RSHO, RUPA, RELB},                 {LELB, LFRM, LWRA, LWRB},
      {RELB, RFRM, RWRA, RWRB},           {LWRA, LWRB, LFIN},
      {RWRA, RWRB, RFIN},                 {LTHI, LKNE, LFWT, LBWT},
      {RTHI, RKNE, RFWT, RBWT},           {LKNE, LSHN, LANK},
      {RKNE, RSHN, RANK},                 {LANK, LHEE, LTOE, LMT5},
      {RANK, RHEE, RTOE, RMT5}};
  return c;
}

// Stand-ins for markers a capture lacks (markers.h, substitute_absent_markers).
enum class Stand { corner, mirror, finger, wand, toe, mt5, heel, unused };
struct Substitute {
  int marker;
  Stand rule;
  int a, b, c;  // the markers the rule reads (-1: none); corner: a + b - c
  double side;  // +1 left, -1 right
  const char* how;
};
const std::vector<Substitute>& substitutes() {
  static const char* corner = "the fourth corner of its segment's other three markers";
  static const std::vector<Substitute> t = {
      {LFHD, Stand::corner, RFHD, LBHD, RBHD, 1, corner}, {RFHD, Stand::corner, LFHD, RBHD, LBHD, -1, corner},
      {LBHD, Stand::corner, LFHD, RBHD, RFHD, 1, corner}, {RBHD, Stand::corner, RFHD, LBHD, LFHD, -1, corner},
      {LFWT, Stand::corner, RFWT, LBWT, RBWT, 1, corner}, {RFWT, Stand::corner, LFWT, RBWT, LBWT, -1, corner},
      {LBWT, Stand::corner, LFWT, RBWT, RFWT, 1, corner}, {RBWT, Stand::corner, RFWT, LBWT, LFWT, -1, corner},
      {CLAV, Stand::corner, C7, STRN, T10, 0, corner},    {STRN, Stand::corner, CLAV, T10, C7, 0, corner},
      {C7, Stand::corner, CLAV, T10, STRN, 0, corner},    {T10, Stand::corner, C7, STRN, CLAV, 0, corner},
      {LSHO, Stand::mirror, RSHO, -1, -1, 1, "the other shoulder mirrored in the thorax's mid-plane"},
      {RSHO, Stand::mirror, LSHO, -1, -1, -1, "the other shoulder mirrored in the thorax's mid-plane"},
      {LFIN, Stand::finger, LWRA, LWRB, LELB, 1, "80 mm past the wrist along the forearm: the hand's orientation comes from the wrist markers and the forearm"},
      {RFIN, Stand::finger, RWRA, RWRB, RELB, -1, "80 mm past the wrist along the forearm: the hand's orientation comes from the wrist markers and the forearm"},
      {LTHI, Stand::wand, LFWT, LKNE, -1, 1, "a point lateral to the thigh"},
      {RTHI, Stand::wand, RFWT, RKNE, -1, -1, "a point lateral to the thigh"},
      {LSHN, Stand::wand, LKNE, LANK, -1, 1, "a point lateral to the shank"},
      {RSHN, Stand::wand, RKNE, RANK, -1, -1, "a point lateral to the shank"},
      {LTOE, Stand::toe, LMT5, LHEE, -1, 1, "ahead of and medial to the 5th metatarsal marker"},
      {RTOE, Stand::toe, RMT5, RHEE, -1, -1, "ahead of and medial to the 5th metatarsal marker"},
      {LMT5, Stand::mt5, LTOE, LHEE, -1, 1, "behind and lateral to the toe marker"},
      {RMT5, Stand::mt5, RTOE, RHEE, -1, -1, "behind and lateral to the toe marker"},
      {LHEE, Stand::heel, LANK, LTOE, -1, 1, "behind, medial to and below the ankle marker"},
      {RHEE, Stand::heel, RANK, RTOE, -1, -1, "behind, medial to and below the ankle marker"},
      {RBAC, Stand::unused, -1, -1, -1, 0, "not used by the solver"},
      {LUPA, Stand::unused, -1, -1, -1, 0, "not used by the solver"},
      {RUPA, Stand::unused, -1, -1, -1, 0, "not used by the solver"},
      {LFRM, Stand::unused, -1, -1, -1, 0, "not used by the solver"},
      {RFRM, Stand::unused, -1, -1, -1, 0, "not used by the solver"},
  };
  return t;
}
const Substitute* substitute_of(int m) {
  for (const auto& s : substitutes())
    if (s.marker == m) return &s;
  return nullptr;
}
// Every marker a stand-in reads: its a, b, c, plus the pelvis (lateral axes) or the thorax (mirror).
std::vector<int> substitute_inputs(const Substitute& s) {
  std::vector<int> in;
  for (int k : {s.a, s.b, s.c})
    if (k >= 0) in.push_back(k);
  if (s.rule == Stand::wand) in.insert(in.end(), {LFWT, RFWT, LBWT, RBWT});
  if (s.rule == Stand::mirror) in.insert(in.end(), {C7, T10, CLAV, STRN});
  return in;
}

// Best rigid transform (Kabsch) taking points a[i] onto b[i].
bool rigid_fit(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b, Eigen::Matrix3d& R, Eigen::Vector3d& t) {
  const size_t n = a.size();
  if (n < 3) return false;
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) { ca += a[i]; cb += b[i]; }
  ca /= static_cast<double>(n); cb /= static_cast<double>(n);
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) H += (a[i] - ca) * (b[i] - cb).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (svd.singularValues()(1) < 1e-6 * std::max(1.0, svd.singularValues()(0))) return false;  // collinear
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  R = svd.matrixV() * D * svd.matrixU().transpose();
  t = cb - R * ca;
  return true;
}

}  // namespace

bool MarkerData::is_absent(int m) const { return std::find(absent.begin(), absent.end(), m) != absent.end(); }

bool has_marker_substitute(int marker) { return substitute_of(marker) != nullptr; }

MarkerData extract_markers(const C3dFile& c3d) {
  const auto& names = marker_names();
  std::vector<int> column(kMarkerCount, -1);
  for (int p = 0; p < c3d.point_count(); ++p) {
    const std::string n = strip_prefix(c3d.labels[static_cast<size_t>(p)]);
    for (int m = 0; m < kMarkerCount; ++m)
      if (n == names[static_cast<size_t>(m)] && column[static_cast<size_t>(m)] < 0) column[static_cast<size_t>(m)] = p;
  }
  std::string missing;
  for (int m = 0; m < kMarkerCount; ++m)
    if (column[static_cast<size_t>(m)] < 0 && !has_marker_substitute(m)) missing += (missing.empty() ? "" : ", ") + names[static_cast<size_t>(m)];
  if (!missing.empty()) throw std::runtime_error(c3d.path + ": missing required markers: " + missing);
  if (c3d.frames == 0) throw std::runtime_error(c3d.path + ": the capture has no frames");

  MarkerData d;
  d.frames = c3d.frames;
  d.rate_hz = c3d.rate_hz;
  d.pos.assign(static_cast<size_t>(d.frames) * kMarkerCount, Eigen::Vector3d::Zero());
  d.seen.assign(d.pos.size(), 0);
  for (int f = 0; f < d.frames; ++f)
    for (int m = 0; m < kMarkerCount; ++m) {
      const int p = column[static_cast<size_t>(m)];
      if (p < 0 || !c3d.seen(f, p)) continue;
      const Eigen::Vector3d v = c3d.at(f, p).cast<double>();
      if (v.x() == 0 && v.y() == 0 && v.z() == 0) continue;
      d.at(f, m) = v;
      d.seen[static_cast<size_t>(f) * kMarkerCount + static_cast<size_t>(m)] = 1;
    }
  // A capture whose data is mostly zeros or unseen (a zeroed or lost data section) would be
  // "gap-filled" into a held pose: refuse it instead.
  size_t seen = 0;
  for (unsigned char v : d.seen) seen += v;
  if (double(seen) < kMinMarkerCoverage * double(d.seen.size())) {
    char pct[32];
    std::snprintf(pct, sizeof pct, "%.1f%%", 100.0 * double(seen) / double(d.seen.size()));
    throw std::runtime_error(c3d.path + ": only " + pct + " of the marker samples (" + std::to_string(kMarkerCount) + " markers x " +
                             std::to_string(d.frames) + " frames) hold data: the data section is zeroed or lost");
  }
  for (int m = 0; m < kMarkerCount; ++m) {
    bool any = false;
    for (int f = 0; f < d.frames && !any; ++f) any = d.was_seen(f, m);
    if (any) continue;
    if (!has_marker_substitute(m)) throw std::runtime_error(c3d.path + ": marker " + names[static_cast<size_t>(m)] + " is missing in every frame");
    d.absent.push_back(m);
  }
  for (int m : d.absent)
    for (int in : substitute_inputs(*substitute_of(m)))
      if (d.is_absent(in))
        throw std::runtime_error(c3d.path + ": markers " + names[static_cast<size_t>(m)] + " and " + names[static_cast<size_t>(in)] +
                                 " are both missing: the solver needs one of them");
  return d;
}

namespace {
int reject_spikes_pass(MarkerData& d, int h, double spike_mm) {
  // A sample further than spike_mm from the per-axis running median (window 2h+1) of its marker's
  // measured samples is a labelling glitch (a swap or a ghost marker), not motion: mark it unseen.
  const int F = d.frames;
  int rejected = 0;
  std::vector<double> w[3];
  std::vector<unsigned char> bad(d.seen.size(), 0);
  for (int m = 0; m < kMarkerCount; ++m)
    for (int f = 0; f < F; ++f) {
      if (!d.was_seen(f, m)) continue;
      for (auto& v : w) v.clear();
      for (int k = std::max(0, f - h); k <= std::min(F - 1, f + h); ++k)
        if (d.was_seen(k, m))
          for (int a = 0; a < 3; ++a) w[a].push_back(d.at(k, m)[a]);
      Eigen::Vector3d med;
      for (int a = 0; a < 3; ++a) {
        std::nth_element(w[a].begin(), w[a].begin() + static_cast<long>(w[a].size() / 2), w[a].end());
        med[a] = w[a][w[a].size() / 2];
      }
      if ((d.at(f, m) - med).norm() > spike_mm) bad[static_cast<size_t>(f) * kMarkerCount + static_cast<size_t>(m)] = 1;
    }
  for (int m = 0; m < kMarkerCount; ++m) {
    // Never drop every sample of a marker: if nothing would remain, the marker is left as it is.
    bool keeps_one = false;
    for (int f = 0; f < F && !keeps_one; ++f) {
      const size_t i = static_cast<size_t>(f) * kMarkerCount + static_cast<size_t>(m);
      keeps_one = d.seen[i] && !bad[i];
    }
    if (!keeps_one) continue;
    for (int f = 0; f < F; ++f) {
      const size_t i = static_cast<size_t>(f) * kMarkerCount + static_cast<size_t>(m);
      if (bad[i] && d.seen[i]) { d.seen[i] = 0; ++rejected; }
    }
  }
  return rejected;
}
}  // namespace

int reject_spikes(MarkerData& d, const GapFillOptions& opt) {
  // A short window with a tight threshold catches brief glitches without bending fast arcs; a long
  // window with a loose one catches glitches lasting several frames.
  int n = reject_spikes_pass(d, opt.spike_half_window, opt.spike_mm);
  n += reject_spikes_pass(d, opt.long_spike_half_window, opt.long_spike_mm);
  return n;
}

std::vector<GapReport> fill_gaps(MarkerData& d, const GapFillOptions& opt) {
  std::vector<GapReport> reports;
  const int F = d.frames;
  // Pass 1: long gaps from rigid clusters (using only measured neighbours), so that pass 2 can
  // interpolate whatever is left.
  std::vector<unsigned char> filled = d.seen;
  auto ok = [&](int f, int m) { return filled[static_cast<size_t>(f) * kMarkerCount + static_cast<size_t>(m)] != 0; };
  for (int m = 0; m < kMarkerCount; ++m) {
    if (d.is_absent(m)) continue;  // no measurement to fill from: substitute_absent_markers
    int f = 0;
    while (f < F) {
      if (d.was_seen(f, m)) { ++f; continue; }
      int g0 = f;
      while (f < F && !d.was_seen(f, m)) ++f;
      const int g1 = f - 1;
      const bool bounded = g0 > 0 && f < F;
      const bool is_long = (g1 - g0 + 1) > opt.max_short_gap;
      if (!is_long) continue;
      GapReport rep{marker_names()[static_cast<size_t>(m)], g0, g1, "linear"};
      if (!bounded) rep.filled_by = "hold";
      bool all_cluster = true;
      for (int k = g0; k <= g1; ++k) {
        bool done = false;
        for (const auto& cl : clusters()) {
          if (std::find(cl.begin(), cl.end(), m) == cl.end()) continue;
          // Reference frame: the nearest frame where the marker and >= 3 cluster mates were seen.
          std::vector<int> mates;
          for (int o : cl) if (o != m && d.was_seen(k, o)) mates.push_back(o);
          if (mates.size() < 3) continue;
          int ref = -1;
          for (int dist = 1; dist < F && ref < 0; ++dist)
            for (int r : {k - dist, k + dist}) {
              if (r < 0 || r >= F || ref >= 0 || !d.was_seen(r, m)) continue;
              bool all = true;
              for (int o : mates) all = all && d.was_seen(r, o);
              if (all) ref = r;
            }
          if (ref < 0) continue;
          std::vector<Eigen::Vector3d> a, b;
          for (int o : mates) { a.push_back(d.at(ref, o)); b.push_back(d.at(k, o)); }
          Eigen::Matrix3d R; Eigen::Vector3d t;
          if (!rigid_fit(a, b, R, t)) continue;
          d.at(k, m) = R * d.at(ref, m) + t;
          filled[static_cast<size_t>(k) * kMarkerCount + static_cast<size_t>(m)] = 1;
          done = true;
          break;
        }
        all_cluster = all_cluster && done;
      }
      if (all_cluster) rep.filled_by = "rigid cluster";
      reports.push_back(rep);
    }
  }
  for (int m = 0; m < kMarkerCount; ++m) {
    if (d.is_absent(m)) continue;
    bool any = false;
    for (int f = 0; f < F && !any; ++f) any = ok(f, m);
    if (!any) throw std::runtime_error("marker " + marker_names()[static_cast<size_t>(m)] + " is missing in every frame");
  }
  // Pass 2: remaining holes: short ones by cubic Hermite (Catmull-Rom tangents) between the bounding frames,
  // holding the nearest value at the ends of the capture.
  for (int m = 0; m < kMarkerCount; ++m) {
    if (d.is_absent(m)) continue;
    int f = 0;
    while (f < F) {
      if (ok(f, m)) { ++f; continue; }
      const int g0 = f;
      while (f < F && !ok(f, m)) ++f;
      const int a = g0 - 1, b = f;  // bounding valid frames (may be out of range)
      for (int k = g0; k < b; ++k) {
        if (a < 0) { d.at(k, m) = d.at(b, m); continue; }
        if (b >= F) { d.at(k, m) = d.at(a, m); continue; }
        const double span = b - a, s = (k - a) / span;
        const Eigen::Vector3d p0 = d.at(a, m), p1 = d.at(b, m);
        if (b - a - 1 > opt.max_short_gap) { d.at(k, m) = (1 - s) * p0 + s * p1; continue; }  // long: linear
        // Tangents (per unit s) from the one-frame velocity on each side when available.
        Eigen::Vector3d v0 = (a > 0 && ok(a - 1, m)) ? Eigen::Vector3d((p0 - d.at(a - 1, m)) * span) : Eigen::Vector3d(p1 - p0);
        Eigen::Vector3d v1 = (b + 1 < F && ok(b + 1, m)) ? Eigen::Vector3d((d.at(b + 1, m) - p1) * span) : Eigen::Vector3d(p1 - p0);
        const double s2 = s * s, s3 = s2 * s;
        d.at(k, m) = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * v0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * v1;
      }
    }
  }
  for (int m = 0; m < kMarkerCount; ++m)
    if (!d.is_absent(m))
      for (int f = 0; f < F; ++f) filled[static_cast<size_t>(f) * kMarkerCount + static_cast<size_t>(m)] = 1;
  return reports;
}

std::vector<GapReport> substitute_absent_markers(MarkerData& d) {
  std::vector<GapReport> reports;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  auto unit = [](const Eigen::Vector3d& v, const Eigen::Vector3d& fallback) {
    const double n = v.norm();
    return n > 1e-9 ? Eigen::Vector3d(v / n) : fallback;
  };
  auto mid = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return Eigen::Vector3d(0.5 * (a + b)); };
  for (int m : d.absent) {
    const Substitute& s = *substitute_of(m);
    for (int f = 0; f < d.frames; ++f) {
      auto M = [&](int k) -> const Eigen::Vector3d& { return d.at(f, k); };
      const Eigen::Vector3d pelvis_left = unit(mid(M(LFWT), M(LBWT)) - mid(M(RFWT), M(RBWT)), Eigen::Vector3d::UnitY());
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      switch (s.rule) {
        case Stand::corner: x = M(s.a) + M(s.b) - M(s.c); break;
        case Stand::mirror: {
          const Eigen::Vector3d back = mid(M(C7), M(T10)), front = mid(M(CLAV), M(STRN));
          const Eigen::Vector3d centre = mid(back, front);
          const Eigen::Vector3d tup = unit(mid(M(C7), M(CLAV)) - mid(M(T10), M(STRN)), up);
          const Eigen::Vector3d left = unit(tup.cross(front - back), pelvis_left);
          x = M(s.a) - 2 * (M(s.a) - centre).dot(left) * left;
          break;
        }
        case Stand::finger: {
          const Eigen::Vector3d wrist = mid(M(s.a), M(s.b));
          x = wrist + 80 * unit(wrist - M(s.c), -up);
          break;
        }
        case Stand::wand: x = mid(M(s.a), M(s.b)) + s.side * 60 * pelvis_left; break;
        case Stand::toe:
        case Stand::mt5: {
          const Eigen::Vector3d fwd = M(s.a) - M(s.b);
          const Eigen::Vector3d lateral = s.side * unit(up.cross(Eigen::Vector3d(fwd.x(), fwd.y(), 0)), pelvis_left);
          // Typical offsets of this marker set (medians over the ChoreoNet captures): the toe marker
          // sits ~70 mm ahead of and ~95 mm medial to the 5th metatarsal marker, which sits ~100 mm
          // behind and ~50 mm lateral to the toe marker.
          const Eigen::Vector3d ahead = unit(Eigen::Vector3d(fwd.x(), fwd.y(), 0), Eigen::Vector3d::UnitX());
          x = s.rule == Stand::toe ? Eigen::Vector3d(M(s.a) + 70 * ahead - 95 * lateral) : Eigen::Vector3d(M(s.a) - 100 * ahead + 50 * lateral);
          break;
        }
        case Stand::heel: {
          // Typical offset (medians over the ChoreoNet captures, which vary by +-40 mm): ~60 mm
          // behind, ~70 mm medial to and ~60 mm below the ankle marker.
          const Eigen::Vector3d fwd = M(s.b) - M(s.a);
          const Eigen::Vector3d ahead = unit(Eigen::Vector3d(fwd.x(), fwd.y(), 0), Eigen::Vector3d::UnitX());
          x = M(s.a) - 60 * ahead - 70 * s.side * up.cross(ahead) - 60 * up;
          break;
        }
        case Stand::unused: x = M(STRN); break;  // any finite point: nothing reads it
      }
      d.at(f, m) = x;
    }
    reports.push_back({marker_names()[static_cast<size_t>(m)], 0, d.frames - 1, std::string("absent from the capture; stands in: ") + s.how});
  }
  return reports;
}

}  // namespace choreo::motion
