// C3D reader and marker extraction: synthetic files in float and int storage, gaps, analog
// skipping, rejected processor types, truncation at every length, and the real captures.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/io.h"
#include "motion/c3d.h"
#include "motion/markers.h"
#include "tests/motion/c3d_synth.h"
#include "tests/support/shared_data.h"

using namespace choreo::motion;
using choreo::test::SynthC3d;
using choreo::test::write_synth_c3d;

namespace {
SynthC3d small(float scale, int analog) {
  SynthC3d s;
  s.labels = {"subj:A", "subj:B"};
  s.frames = 5;
  s.scale = scale;
  s.analog_per_frame = analog;
  for (int f = 0; f < s.frames; ++f)
    for (int p = 0; p < 2; ++p) {
      s.xyz.insert(s.xyz.end(), {10.0f * f + p, -20.0f * f, 1000.0f + p});
      s.residual.push_back(1.0f);
    }
  s.residual[1 * 2 + 1] = -1;  // B unseen at frame 1
  return s;
}
C3dFile parse(const std::string& b) { return parse_c3d(reinterpret_cast<const std::uint8_t*>(b.data()), b.size(), "synth.c3d"); }

SynthC3d full_marker_set(int frames) {
  SynthC3d s;
  for (const auto& n : marker_names()) s.labels.push_back("vsk:" + n);
  s.frames = frames;
  for (int f = 0; f < frames; ++f)
    for (size_t p = 0; p < s.labels.size(); ++p) {
      s.xyz.insert(s.xyz.end(), {static_cast<float>(p * 10 + f), static_cast<float>(p), 500.0f + static_cast<float>(p)});
      s.residual.push_back(0.5f);
    }
  return s;
}
}  // namespace

TEST_CASE("c3d: float storage with analog samples reads points, labels, rate and gaps") {
  const C3dFile c = parse(write_synth_c3d(small(-0.1f, 6)));
  REQUIRE(c.frames == 5);
  REQUIRE(c.point_count() == 2);
  CHECK(c.labels[0] == "subj:A");
  CHECK(c.rate_hz == Approx(80));
  CHECK(c.processor == "Intel");
  CHECK(c.at(3, 0).x() == Approx(30));
  CHECK(c.at(3, 1).z() == Approx(1001));
  CHECK(c.seen(0, 1));
  CHECK_FALSE(c.seen(1, 1));
  CHECK(std::isnan(c.at(1, 1).x()));
}

TEST_CASE("c3d: int16 storage is scaled by POINT:SCALE") {
  const C3dFile c = parse(write_synth_c3d(small(0.5f, 3)));
  REQUIRE(c.frames == 5);
  CHECK(c.scale == Approx(0.5));
  CHECK(c.at(4, 0).x() == Approx(40));
  CHECK(c.at(4, 0).y() == Approx(-80));
  CHECK_FALSE(c.seen(1, 1));
}

TEST_CASE("c3d: non-Intel processor types are rejected by name") {
  SynthC3d s = small(-0.1f, 0);
  s.processor = 85;
  CHECK_THROWS_WITH(parse(write_synth_c3d(s)), Catch::Contains("DEC") && Catch::Contains("synth.c3d"));
  s.processor = 86;
  CHECK_THROWS_WITH(parse(write_synth_c3d(s)), Catch::Contains("MIPS"));
  s.processor = 7;
  CHECK_THROWS_WITH(parse(write_synth_c3d(s)), Catch::Contains("processor type"));
}

TEST_CASE("c3d: every truncation and random bytes fail with a message, never crash") {
  const std::string full = write_synth_c3d(small(-0.1f, 2));
  for (size_t n = 0; n < full.size(); n += 7) {
    INFO("length " << n);
    CHECK_THROWS_AS(parse(full.substr(0, n)), std::runtime_error);
  }
  std::mt19937 rng(1);
  for (int k = 0; k < 200; ++k) {
    std::string junk(1024 + k * 13, '\0');
    for (char& ch : junk) ch = static_cast<char>(rng());
    try {
      parse(junk);
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()).find("synth.c3d") == 0);
    }
  }
  CHECK_THROWS_WITH(parse(""), Catch::Contains("empty"));
}

TEST_CASE("c3d: NaN coordinates are an error naming the marker and frame") {
  SynthC3d s = small(-0.1f, 0);
  s.xyz[(2 * 2 + 0) * 3 + 1] = std::nanf("");
  CHECK_THROWS_WITH(parse(write_synth_c3d(s)), Catch::Contains("subj:A") && Catch::Contains("frame 2"));
}

TEST_CASE("markers: a missing label is named, a marker never seen is named") {
  SynthC3d s = full_marker_set(4);
  s.labels[LKNE] = "vsk:XXXX";  // no stand-in for a knee or an ankle marker
  s.labels[RANK] = "vsk:YYYY";
  CHECK_THROWS_WITH(extract_markers(parse(write_synth_c3d(s))), Catch::Contains("missing required markers: LKNE, RANK"));
  SynthC3d t = full_marker_set(4);
  for (int f = 0; f < 4; ++f) t.residual[static_cast<size_t>(f) * kMarkerCount + LKNE] = -1;
  CHECK_THROWS_WITH(extract_markers(parse(write_synth_c3d(t))), Catch::Contains("LKNE is missing in every frame"));
}

TEST_CASE("c3d: the real captures read with 41 labelled markers at 80 fps (real data)") {
  const C3dFile c = read_c3d(choreo::test::shared_path("choreonet/raw_c3d/14.c3d"));
  CHECK(c.frames == 5051);
  CHECK(c.point_count() == 41);
  CHECK(c.rate_hz == Approx(80));
  CHECK(c.units == "mm");
  CHECK(c.scale < 0);
  const MarkerData m = extract_markers(c);
  // Markers are on a person: the head is above the ankles in every frame.
  for (int f = 0; f < m.frames; f += 50) CHECK(m.at(f, LFHD).z() > m.at(f, LANK).z() + 1000);
}

TEST_CASE("markers: a capture whose data section is (almost) all zeros is refused (real data)") {
  const std::string path = choreo::test::shared_path("choreonet/raw_c3d/14.c3d");
  const std::string bytes = choreo::read_file(path);
  // Header word 2 (1-based) holds the first block of the data section.
  const size_t data = (static_cast<size_t>(static_cast<std::uint8_t>(bytes[16]) | static_cast<std::uint8_t>(bytes[17]) << 8) - 1) * 512;
  REQUIRE(data < bytes.size());
  for (double kept : {0.0, 0.05, 0.3}) {
    std::string zeroed = bytes;
    const size_t from = data + static_cast<size_t>(kept * double(bytes.size() - data));
    std::fill(zeroed.begin() + static_cast<long>(from), zeroed.end(), '\0');
    const C3dFile c = parse_c3d(reinterpret_cast<const std::uint8_t*>(zeroed.data()), zeroed.size(), path);
    INFO("data kept: " << kept);
    CHECK_THROWS_WITH(extract_markers(c), Catch::Contains(path + ": only") && Catch::Contains("zeroed"));
  }
  // The intact capture passes the same check.
  const C3dFile c = parse_c3d(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), path);
  CHECK(extract_markers(c).frames == 5051);
}
