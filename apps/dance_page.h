// The page `choreo dance` writes: one self-contained HTML file that plays the music and draws the
// dancing skeleton in sync with it (the audio element's clock drives the animation), with the CAU
// timeline underneath. No network, no libraries: opens from disk in any browser.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "motion/skeleton.h"

namespace choreo::app {

struct PageCAU {
  std::string tag;       // e.g. "C-14-1"
  double start_s = 0;    // music time where the unit starts
  double end_s = 0;
  int beats = 0;
};

struct PageMotion {
  std::vector<std::string> joint_names;
  std::vector<int> parents;           // -1 for the root
  double fps = 30;                    // of `positions`
  double start_s = 0;                 // music time of frame 0
  // [frames][joints][3] world positions in metres, y up
  std::vector<std::vector<std::array<float, 3>>> positions;
};

struct PageData {
  std::string title;
  std::string audio_file;  // relative to the page (the song copied next to it)
  std::vector<PageCAU> timeline;
  PageMotion motion;
  std::vector<double> beats;  // music beat times (s), drawn as ticks
};

// The page's view of a motion: Z-up millimetres (motion/) -> Y-up metres, at about 30 fps.
PageMotion page_motion(const motion::Motion& m);

// Writes atomically (temp + rename). Throws std::runtime_error naming the path on failure.
void write_dance_page(const std::string& path, const PageData& data);

}  // namespace choreo::app
