// Writes tiny synthetic seed files for the fuzzers: fuzz_seeds C3D_DIR BVH_DIR. C3D files in float
// and int storage, with gaps and analog samples, including the full marker set; BVH files from
// procedural motion in a few rotation orders plus a hand-written minimal one.
#include <filesystem>
#include <fstream>
#include <iostream>

#include "motion/bvh.h"
#include "motion/markers.h"
#include "tests/motion/c3d_synth.h"
#include "tests/motion/procedural.h"

namespace {
void put(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_seeds DIR (writes DIR/<target>/ for every fuzz target)\n";
    return 2;
  }
  const std::string root = argv[1], c3d = root + "/c3d", bvh = root + "/bvh";
  std::filesystem::create_directories(c3d);
  std::filesystem::create_directories(bvh);
  int n = 0;
  for (float scale : {-0.1f, 0.25f})
    for (int analog : {0, 4})
      for (bool full : {false, true}) {
        choreo::test::SynthC3d s;
        if (full) {
          for (const auto& name : choreo::motion::marker_names()) s.labels.push_back("s:" + name);
        } else {
          s.labels = {"A", "B", "C"};
        }
        s.frames = full ? 6 : 4;
        s.scale = scale;
        s.analog_per_frame = analog;
        for (int f = 0; f < s.frames; ++f)
          for (size_t p = 0; p < s.labels.size(); ++p) {
            s.xyz.insert(s.xyz.end(), {static_cast<float>(10 * p + f), static_cast<float>(p), 900.0f - static_cast<float>(p)});
            s.residual.push_back((f + static_cast<int>(p)) % 5 == 0 ? -1.0f : 1.0f);
          }
        put(c3d + "/seed" + std::to_string(n++) + ".c3d", choreo::test::write_synth_c3d(s));
      }
  const choreo::motion::Motion m = choreo::test::procedural_dance(3);
  for (const char* order : {"ZXY", "XYZ"}) {
    choreo::motion::BvhOptions o;
    o.order = order;
    put(bvh + "/dance_" + order + ".bvh", choreo::motion::format_bvh(m, o));
  }
  put(bvh + "/minimal.bvh",
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.0125\n0 0 0 0 0 0\n1 2 3 10 20 30\n");
  std::cout << "fuzz_seeds: " << n << " C3D and 3 BVH seeds\n";
  return 0;
}
