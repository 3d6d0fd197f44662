// `choreo mocap stitch --cau LIST --beats FILE -o OUT.bvh`: a dance from a CAU sequence and music
// beat times: clips warped onto the beats, root-aligned, transitions linearly blended.
// LIST is comma-separated tags or a file with one tag per line; FILE holds one beat time (seconds)
// per line (audio/times_io.h: madmom's .beats files with the beat's position in the bar read too).
#include <filesystem>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "apps/cli.h"
#include "apps/cmd_mocap.h"
#include "audio/times_io.h"
#include "motion/bvh.h"
#include "motion/cau_list.h"
#include "core/io.h"
#include "motion/stitch.h"

namespace {
using namespace choreo;

// --cau LIST: the tags themselves, or a file holding them.
std::vector<std::string> read_cau_list(const std::string& spec) {
  const bool file = std::filesystem::is_regular_file(spec);
  try {
    return motion::parse_cau_list(file ? read_file(spec) : spec, file ? spec : "option --cau");
  } catch (const std::invalid_argument& e) {
    // An empty list is a usage error; a tag that is not one is an error in the input, as when the
    // stitcher finds it.
    const std::string what = e.what();
    if (what.find(": entry ") != std::string::npos) throw std::runtime_error(what);
    throw cli::UsageError(what + "\n");
  }
}

int run_stitch(const std::vector<std::string>& argv) {
  cli::Args args("mocap stitch", "Build a dance BVH from a CAU sequence and music beat times (linear blending baseline).");
  args.option("--cau", "LIST", "CAU tags, comma-separated, or a file with one per line")
      .option("--beats", "FILE", "beat times in seconds, one per line")
      .option("-o", "OUT.bvh", "output BVH")
      .option("--pack", "DIR", "motion pack", motion::MotionPack::default_dir())
      .option("--gap", "W", "frames blended around each transition", "64")
      .option("--timeline", "OUT.json", "also write the clip placements and transition windows as JSON")
      .flag("--hold-missing", "hold the previous pose through CAUs that have no motion (default: fail)");
  if (!args.parse(argv)) return 0;
  for (const char* o : {"--cau", "--beats", "-o"})
    if (!args.has(o)) throw cli::usage_error(args, std::string("missing ") + o);
  motion::StitchOptions so;
  so.hold_missing = args.has("--hold-missing");
  try {
    so.gap = args.get_int("--gap", 0, 1000);
  } catch (const cli::UsageError& e) {
    throw cli::usage_error(args, e.what());
  }
  const auto tags = read_cau_list(args.get("--cau"));
  const auto beats = choreo::audio::read_times(args.get("--beats"));
  const motion::MotionPack pack = motion::MotionPack::load(args.get("--pack"));
  motion::StitchedDance d;
  try {
    d = motion::stitch_dance(pack, tags, beats, so);
  } catch (const std::invalid_argument& e) {
    // The beats file is to blame only for the messages about beats (stitch.h); the rest are the tags'.
    const std::string what = e.what();
    throw std::runtime_error((what.find("beat") != std::string::npos ? args.get("--beats")
                              : std::filesystem::is_regular_file(args.get("--cau")) ? args.get("--cau") : "option --cau") + ": " + what);
  }
  motion::write_bvh(args.get("-o"), d.motion);
  if (args.has("--timeline")) {
    nlohmann::json tl;
    tl["fps"] = d.motion.fps;
    tl["frames"] = d.motion.frames();
    tl["clips"] = nlohmann::json::array();
    for (const auto& c : d.clips)
      tl["clips"].push_back({{"tag", c.tag}, {"first_frame", c.first_frame}, {"frames", c.frames}, {"held", c.held}});
    tl["transitions"] = nlohmann::json::array();
    for (const auto& w : d.transitions)
      tl["transitions"].push_back({{"boundary", w.boundary}, {"gap_start", w.gap_start}, {"gap_len", w.gap_len},
                                   {"window_start", w.window_start}, {"window_len", w.window_len}});
    choreo::write_file_atomic(args.get("--timeline"), tl.dump(1) + "\n");
  }
  std::cerr << "wrote " << args.get("-o") << ": " << tags.size() << " CAUs, " << d.motion.frames() << " frames, " << d.transitions.size()
            << " blended transitions\n";
  return 0;
}

cli::MocapRegistrar reg("stitch", "stitch CAU clips onto music beats into one BVH", run_stitch);
}  // namespace
