// How stage 2 is measured (`choreo eval-inpaint`): transitions filled by linear blending and by the
// inpainting nets, scored on ground-truth gaps cut into held-out captures and on the real
// transitions that stitching CAU clips makes, plus the beat alignment of a whole dance beside a
// music-blind control. docs/method.md §6 states the protocol, docs/models.md the numbers.
//
// Ground-truth gaps: windows of W + 2·64 frames start every 96 frames of a held-out capture; the
// middle W frames (the gap) are filled by each method from the 64 frames of context on each side.
// Real transitions: the expert dances' CAU sequences are stitched from the motion pack on their own
// beat grid with a W-frame gap at every boundary between two different clips; there is no truth.
// FID: 16-frame segments centred every 4 frames of a gap, encoded by a motion autoencoder trained on
// the training captures, against the segments of the held-out captures (every 4 frames).
//
// Units: degrees, mm, cm/s, m/s^3. Dims: W gap, T = W + 128 window, L = 16 segment frames,
// J joints, C = 3·J channels per frame, K = 32 code.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/method/choreography.h"
#include "apps/method/stage2.h"
#include "core/stats.h"
#include "motion/foot_plant.h"
#include "motion/motion_pack.h"
#include "motion/motion_quality.h"
#include "nn/motion_autoencoder.h"

namespace choreo::method {

// The ground-truth gap layout: a window of gap + 2·context frames, the gap in its middle; windows
// start every `hop` frames.
struct GapLayout {
  int gap = 64, context = 64, hop = 96;
  // The clean-up every method's gaps get before they are scored (motion/foot_plant); none: the
  // gaps as blended or inpainted.
  std::optional<motion::FootPlantOptions> plant;
  int window() const { return gap + 2 * context; }
  int gap_start() const { return context; }  // within the window
};
// Throws std::invalid_argument unless gap >= 2 and the window divides by 16 (the U-Net pools 4 times).
void check_layout(const GapLayout& g);
// Starts of the protocol's windows on a motion of `frames` frames: 0, hop, 2·hop, … while the
// window fits inside the motion.
std::vector<int> gap_window_starts(int frames, const GapLayout& g);

constexpr int kSegmentFrames = 16, kSegmentHop = 4;
// First frames of the FID segments of a gap [gap_start, gap_start + gap): 16-frame segments
// centred on gap_start, gap_start + 4, … (gap / 4 of them, at least one), so the segments at the
// ends straddle the joins, where blending shows most.
std::vector<int> gap_segment_starts(int gap_start, int gap);

// The autoencoder's input for the segment of m at frames [first, first + L): every joint's global
// position, in metres, on the extractor's reference skeleton (so body size does not count),
// relative to the root's ground position at `first` and turned so the root heads along +x there.
// [L·C] appended to `out`.
struct MotionFeatures;
void segment_features(const MotionFeatures& feat, const motion::Motion& m, int first, std::vector<float>* out);

// The FID feature extractor: the autoencoder, its per-input normalisation and reference skeleton,
// and the names of the captures it was trained on (an evaluation refuses to score those).
struct MotionFeatures {
  std::unique_ptr<nn::MotionAutoencoder> net;
  std::vector<float> mean, scale;                 // [L·C] input = (x - mean) / scale
  std::vector<Eigen::Vector3d> offsets;           // [J] the reference skeleton's bone offsets (mm)
  std::vector<std::string> joint_names;           // [J]
  std::vector<std::string> trained_on;            // capture names (file stems)
  long steps = 0;
  double final_loss = 0;                          // mean squared reconstruction error, normalised units
  // [N·L·C] segments -> [N·K] codes.
  std::vector<float> encode(const std::vector<float>& segments) const;
  // Mean squared reconstruction error (normalised units) of [N·L·C] segments.
  double reconstruction_error(const std::vector<float>& segments) const;
};

struct FeatureTrainOptions {
  int steps = 2000, batch = 128;
  double lr = 1e-3;  // Adam
  std::uint64_t seed = 0;
};
// Trains the extractor on random segments of `train` (names: their capture names). The first
// motion's skeleton becomes the reference skeleton. Deterministic; progress on stderr.
MotionFeatures train_motion_features(const std::vector<motion::Motion>& train, const std::vector<std::string>& names,
                                     const FeatureTrainOptions& opt);
void save_motion_features(const MotionFeatures& feat, const std::string& path);
// Throws "<path>: <problem>" for a missing file or one that is not a motion feature extractor.
MotionFeatures load_motion_features(const std::string& path);

// Gaussian statistics of the codes of every segment (every kSegmentHop frames) of `motions`.
GaussianStats reference_stats(const MotionFeatures& feat, const std::vector<motion::Motion>& motions);

// One gap for the nets: the window of `motion` that starts at `window_start`, whose gap
// [window_start + g.gap_start(), + g.gap) already holds the linear blend (the nets see that window
// with the gap zeroed and add their output to the blend, as `choreo dance` runs them).
struct GapJob {
  motion::Motion* motion;
  int window_start;
};
// Fills every job's gap with the nets (built for g.window() frames by nets_at_window), in batches.
void inpaint_gaps(InpaintModels& nets, const GapLayout& g, const std::vector<GapJob>& jobs);

// One method's scores pooled over gaps (means of the pooled sums). Joint, root and heading errors
// and the skating on the truth's contacts exist only where there is a truth; `skate_mm_s` takes the
// contacts from the method's own motion.
struct MethodScores {
  motion::Pooled joint_deg, root_mm, heading_deg, skate_mm_s, skate_on_truth_mm_s, jerk_m_s3;
  std::vector<float> segments;  // [N·L·C] FID segments
  double fid = 0;
};

struct GapEvaluation {
  GapLayout layout;
  int windows = 0;
  bool has_nets = false;
  MethodScores linear, inpaint, truth;
};
// Ground-truth gaps of every held-out motion (at most `max_windows` windows per motion if > 0).
// `nets` null or not loaded: linear only. FIDs against `reference`.
GapEvaluation evaluate_gaps(const std::vector<motion::Motion>& held_out, const GapLayout& g, InpaintModels* nets,
                            const MotionFeatures& feat, const GaussianStats& reference,
                            const motion::ContactOptions& contact, int max_windows = 0);

struct TransitionEvaluation {
  int dances = 0, transitions = 0;
  long reference_segments = 0;  // clip segments clear of every gap: the FID reference
  int skipped_short = 0;  // boundaries whose clips are too short for a W-frame gap with full context
  bool has_nets = false;
  MethodScores linear, inpaint;
};
// Real transitions: each expert dance's units that have motion in `pack`, stitched on the dance's
// annotated beat period (from 1 s into the music), a W-frame gap at each boundary between two
// different CAUs (at most `max_dances` dances if > 0, in the given order). The FID reference is
// the real motion these transitions join: every segment of the same stitched dances (every 4
// frames) that overlaps no gap, so a transition is compared with the clips around it.
TransitionEvaluation evaluate_real_transitions(const motion::MotionPack& pack, const std::vector<ExpertDance>& dances,
                                               const GapLayout& g, InpaintModels* nets, const MotionFeatures& feat,
                                               const motion::ContactOptions& contact, int max_dances = 0);

// The transitions of a `choreo dance` output folder (its units from timeline.json on its song's
// beats from beats.txt, stitched from `pack` with a W-frame gap), scored as above; the reference
// is the same dance's gap-free motion.
TransitionEvaluation evaluate_dance_transitions(const std::string& dance_dir, const motion::MotionPack& pack,
                                                const GapLayout& g, InpaintModels* nets, const MotionFeatures& feat,
                                                const motion::ContactOptions& contact);

// The beat alignment of a `choreo dance` output folder (timeline.json, beats.txt, dance.bvh): the
// AIST++ score of the dance's kinematic beats against the music's beats over the danced span,
// beside the same units stitched onto the beat grid shifted by half a beat (a dance that does not
// follow the music scores the same on both), and the score that beats placed at random would get.
struct BeatAlignment {
  double score = 0, shifted_score = 0, shift_s = 0;
  double chance_score = 0;  // the expected score of a kinematic beat placed uniformly at random in the span
  int kinematic_beats = 0, shifted_kinematic_beats = 0, music_beats = 0;
  std::string transition, feet;  // as the timeline says
};
BeatAlignment dance_beat_alignment(const std::string& dance_dir, const motion::MotionPack& pack, InpaintModels* nets);

}  // namespace choreo::method
