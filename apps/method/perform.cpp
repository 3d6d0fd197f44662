// See perform.h.
#include "apps/method/perform.h"

#include <stdexcept>

namespace choreo::method {

std::vector<bool> units_with_motion(const Vocabulary& vocab, const motion::MotionPack& pack) {
  std::vector<bool> allowed(static_cast<size_t>(vocab.size()), false);
  for (int t = 0; t < vocab.size(); ++t)
    allowed[static_cast<size_t>(t)] = vocab.is_cau(t) && pack.has(vocab.tags[static_cast<size_t>(t)]);
  return allowed;
}

motion::StitchedDance perform_units(const std::vector<GeneratedUnit>& units, const std::vector<double>& beats,
                                    const motion::MotionPack& pack, InpaintModels* inpaint,
                                    const motion::FootPlantOptions* plant) {
  if (units.empty()) throw std::invalid_argument("perform_units: no units");
  std::vector<std::string> tags;
  for (const auto& u : units) tags.push_back(u.tag);
  const int first = units.front().first_beat, last = units.back().first_beat + units.back().beats;
  if (first < 0 || last > static_cast<int>(beats.size()) - 1)
    throw std::invalid_argument("perform_units: the units run past the song's beats");
  std::vector<double> beat_times(beats.begin() + first, beats.begin() + last + 1);
  motion::StitchedDance dance = motion::stitch_dance(pack, tags, beat_times);
  if (inpaint && inpaint->loaded()) inpaint_transitions(dance, *inpaint);
  if (plant) {
    const std::vector<double> floors = motion::ankle_floor_levels(dance.motion);
    for (const motion::TransitionWindow& tw : dance.transitions)
      if (tw.gap_len > 0 && tw.gap_start >= 1 && tw.gap_start + tw.gap_len < dance.motion.frames())
        motion::plant_feet(dance.motion, tw.gap_start, tw.gap_start + tw.gap_len - 1, floors, *plant);
  }
  // A damaged clip or net can make NaNs; no output may carry them.
  const motion::Motion& m = dance.motion;
  for (int f = 0; f < m.frames(); ++f) {
    bool ok = m.root_pos[static_cast<size_t>(f)].allFinite();
    for (int j = 0; j < m.joints() && ok; ++j) ok = m.q(f, j).coeffs().allFinite();
    if (!ok)
      throw std::runtime_error("the performed dance has a non-finite value at frame " + std::to_string(f) +
                               " (a damaged motion clip or inpainting weights)");
  }
  return dance;
}

}  // namespace choreo::method
