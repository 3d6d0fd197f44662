// Stage 1 of ChoreoNet: music → a sequence of choreographic action units (CAUs).
//
// Training (teacher forcing): each expert dance is a sequence of units u_1..u_n on a beat grid.
// Unit i starts at beat B_i = Σ_{j<i} beats_j, i.e. at time t_i = start + B_i · period. Step i of
// a training sequence sees the 10 s music window centred on t_i and the previous unit u_{i−1} (SOD
// first) and is asked for u_i; one more step at the dance's end is asked for EOD.
// Generation: the same model walks over the *tracked* beats of a new song: at beat b it encodes the
// window centred on beat b, picks the next unit from the allowed ones, and jumps b += beats(unit).
//
// Dims: C = 14 feature channels at 100 fps, W = 1000 window frames (10 s), T steps, B sequences.
#pragma once
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "apps/method/choreography.h"
#include "apps/method/resumable.h"
#include "core/rng.h"
#include "core/tensor.h"
#include "nn/cau_predictor.h"

namespace choreo::method {

// A song's model input: [frames][14] at 100 fps, time-major (audio::SongFeatures::model_input()).
struct MusicMatrix {
  std::vector<float> x;  // [frames][14]
  int frames = 0;
  int channels = 14;
};

// Writes the [C][W] window centred on time `center_s` (zeros outside the song) into `out`.
void music_window(const MusicMatrix& m, double center_s, int window, real* out);

struct TrainingSequence {
  std::string dance;                 // for reports
  std::vector<double> centers_s;     // [T] window centres
  std::vector<int> y_prev, target;   // [T] token ids
  const MusicMatrix* music = nullptr;
};

// Cuts each dance into sequences of at most `length` steps (hop `length/2`), as described above.
// With `tracked_beats`, each window centre moves to the nearest tracked beat (as generation sees
// the song) when one lies within half an annotated beat period of it.
std::vector<TrainingSequence> make_sequences(const ExpertDance& d, const MusicMatrix& music, const Vocabulary& v,
                                             int length, const std::vector<double>* tracked_beats = nullptr);

struct Stage1TrainOptions {
  int epochs = 40;
  int batch = 8;
  double lr = 1e-3;  // RMSprop
  double clip = 5.0;
  double weight_decay = 0;  // RMSprop's L2 term
  std::uint64_t seed = 0;
  // Augmentation of the training windows (all off = the paper's training), drawn per sequence:
  bool transpose = false;   // roll the 12 chroma bins by a random 0..11 semitones
  double stretch = 0;       // read the window at a rate 1 ± stretch (uniform), about its centre
  double jitter_s = 0;      // move every window centre by ± jitter_s (uniform, per step)
  // Early stopping on the validation NLL (needs validation sequences): after `patience` epochs
  // without a new best, stop and restore the best epoch's parameters. 0 = train every epoch.
  int patience = 0;
  std::string log_path;     // JSON lines, one per epoch: epoch, step, train_nll, val_nll, lr
  // Full checkpoints (model, RMSprop state, both random streams, the loop's position, the log's
  // length) every checkpoint.every steps; with checkpoint.resume the run continues from one and
  // ends with the same bytes as a run never stopped.
  CheckpointPlan checkpoint;
};

// Augmented window: like music_window, but chroma bins rolled by `semitones` and frames read at
// `rate` × the song's speed about the centre (nearest frame).
void music_window_augmented(const MusicMatrix& m, double center_s, int window, int semitones, double rate, real* out);

struct Stage1Report {
  double train_nll = 0, val_nll = 0, val_accuracy = 0, val_top5 = 0;
  int train_sequences = 0, val_sequences = 0, steps = 0;
  int epochs = 0, best_epoch = 0;  // epochs run; with early stopping, the one whose weights are kept
};

// Trains in place; progress (epoch, loss, rate, ETA) on stderr. Deterministic for a seed.
Stage1Report train_stage1(nn::CAUPredictor& model, const std::vector<TrainingSequence>& train,
                          const std::vector<TrainingSequence>& val, const Stage1TrainOptions& opt);
// Mean NLL, top-1 and top-5 accuracy of the teacher-forced predictions.
void evaluate_stage1(nn::CAUPredictor& model, const std::vector<TrainingSequence>& seqs, double* nll, double* acc,
                     double* top5);

struct GeneratedUnit {
  std::string tag;
  int token = 0;
  int first_beat = 0;  // index into the song's beats
  int beats = 0;
};

struct GenerateOptions {
  std::string style = "auto";   // C, R, T, W or auto (generate_units: infer_style decides;
                                // decode_units alone: the first unit's type)
  double temperature = 1.0;     // 0 = greedy
  int top_k = 5;
  std::uint64_t seed = 0;
  bool repeat = false;          // may a unit follow itself? (the experts do, 15 times in 1,879 steps)
};

// What the decoder asks of a stage-1 model: fill `logp` [V] with the log-probabilities of the next
// unit when the dance is at beat `beat` and the previous unit was `prev` (SOD first). Called once
// per chosen unit, in order, so a recurrent model can keep its state between calls.
using NextUnitScores = std::function<void(int beat, int prev, std::vector<double>& logp)>;

// The decoding rule shared by every stage-1 model and baseline: at beat b (starting at 0) the
// candidates are the allowed CAUs of the style that fit in the beats left (the unit's last beat must
// be one of the n_beats), not the previous unit again unless opt.repeat, an intro/outro pose (X-0-N) only first; it
// samples among the top-k candidates at `temperature` (0: the best), then b += beats(unit), until
// nothing fits.
std::vector<GeneratedUnit> decode_units(const NextUnitScores& scores, const Vocabulary& vocab, int n_beats,
                                        const std::vector<bool>& allowed, const std::vector<int>& unit_beats,
                                        const GenerateOptions& opt);

// User control over the moves: with `include` non-empty only those tags stay allowed; `exclude`
// tags never are. Throws naming a tag the vocabulary does not have (or one that is not a CAU).
std::vector<bool> restrict_units(const Vocabulary& vocab, std::vector<bool> allowed,
                                 const std::vector<std::string>& include, const std::vector<std::string>& exclude);

// The predictor as a scorer for decode_units, walking `beats` of `music` (references are kept: the
// model, music and beats must outlive it).
NextUnitScores predictor_scores(nn::CAUPredictor& model, const MusicMatrix& music, const std::vector<double>& beats);

// The dance type the music asks for: the model's first-step distribution (previous unit SOD, no
// history) on up to 64 windows spread over the song's beats, summed per type over the allowed CAUs,
// averaged; then choose_style with the tempo of those beats. Empty if no type can be danced.
std::string infer_style(nn::CAUPredictor& model, const Vocabulary& vocab, const MusicMatrix& music,
                        const std::vector<double>& beats, const std::vector<bool>& allowed);

// The type with the most `mass` among those with enough allowed `moves` whose tempo range
// (audio/style_tempo.h) holds `bpm`; if none holds it, among all with enough moves (5). The model
// alone mostly says waltz; the tempo tells a cha-cha or a tango (96-150 bpm) from a rumba or a
// waltz (60-110) wherever the ranges do not overlap.
std::string choose_style(const std::map<std::string, double>& mass, const std::map<std::string, int>& moves,
                         double bpm);

// Walks the song's beats; `allowed[token]` says which CAUs stage 2 can dance (have motion);
// `unit_beats[token]` is each CAU's length in beats.
std::vector<GeneratedUnit> generate_units(nn::CAUPredictor& model, const Vocabulary& vocab, const MusicMatrix& music,
                                          const std::vector<double>& beats, const std::vector<bool>& allowed,
                                          const std::vector<int>& unit_beats, const GenerateOptions& opt);

}  // namespace choreo::method
