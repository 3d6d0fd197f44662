// `choreo mocap fk-report C3D...`: solve each capture and print, as a Markdown table, the mean and
// max distance (mm) between FK of the solved skeleton and the marker-derived joint centres, per
// joint over all the captures given, plus one line per capture. docs/motion.md quotes its output.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "apps/cli.h"
#include "apps/cmd_mocap.h"
#include "motion/solver.h"

namespace {
using namespace choreo;

int run_fk_report(const std::vector<std::string>& argv) {
  cli::Args args("mocap fk-report", "Forward-kinematics check of the skeleton solve over C3D captures (Markdown on stdout).");
  args.positional("C3D", "captures (files, or folders whose *.c3d are all used)", true);
  if (!args.parse(argv)) return 0;
  std::vector<std::string> files;
  for (const auto& p : args.positionals()) {
    if (std::filesystem::is_directory(p)) {
      std::vector<std::string> in_dir;
      for (const auto& e : std::filesystem::directory_iterator(p))
        if (e.path().extension() == ".c3d") in_dir.push_back(e.path().string());
      std::sort(in_dir.begin(), in_dir.end());
      files.insert(files.end(), in_dir.begin(), in_dir.end());
    } else {
      files.push_back(p);
    }
  }
  if (files.empty()) throw std::runtime_error("no C3D files given");
  const auto names = motion::dance_skeleton_topology().names;
  std::vector<double> sum(names.size(), 0), mx(names.size(), 0);
  std::vector<std::string> mx_where(names.size());
  long total_frames = 0;
  std::string per_capture;
  for (const auto& f : files) {
    const motion::SolvedCapture s = motion::solve_c3d(f);
    const int F = s.motion.frames();
    total_frames += F;
    double worst = 0, mean_all = 0;
    for (size_t j = 0; j < names.size(); ++j) {
      sum[j] += s.fk_error[j].mean_mm * F;
      mean_all += s.fk_error[j].mean_mm / static_cast<double>(names.size());
      if (s.fk_error[j].max_mm > mx[j]) {
        mx[j] = s.fk_error[j].max_mm;
        mx_where[j] = std::filesystem::path(f).stem().string() + " @" + std::to_string(s.fk_error[j].worst_frame);
      }
      worst = std::max(worst, s.fk_error[j].max_mm);
    }
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %d | %.1f | %.1f | %zu | %d |\n", std::filesystem::path(f).stem().c_str(), F, mean_all, worst,
                  s.long_gaps.size(), s.rejected_samples);
    per_capture += line;
    std::cerr << "fk-report: " << f << " done\n";
  }
  std::printf("FK error per joint over %zu captures (%ld frames), mm\n\n| joint | mean | max | max at |\n|---|---:|---:|---|\n", files.size(), total_frames);
  for (size_t j = 0; j < names.size(); ++j)
    std::printf("| %s | %.1f | %.1f | %s |\n", names[j].c_str(), sum[j] / static_cast<double>(total_frames), mx[j], mx_where[j].c_str());
  std::printf("\nPer capture\n\n| capture | frames | mean over joints | worst | long gaps | glitch samples |\n|---|---:|---:|---:|---:|---:|\n%s",
              per_capture.c_str());
  return 0;
}

cli::MocapRegistrar reg("fk-report", "FK check of the skeleton solve (Markdown table)", run_fk_report);
}  // namespace
