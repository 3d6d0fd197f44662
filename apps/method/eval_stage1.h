// The stage-1 evaluation protocol: k-fold cross-validation by whole dance, stratified by type, so
// every dance with music is held out exactly once and no figure rests on a handful of dances.
//
// For each fold, the predictor is trained from scratch on the other folds' dances (the bigram is
// fitted on the same dances). For each held-out dance it generates over the expert's span of the
// dance's own music — the tracked beats nearest start_pos … end_pos — with the dance's type as the
// style and every CAU of the vocabulary allowed (choosing moves needs no motion), and the result is
// scored by corpus BLEU-4 over all held-out dances of all folds:
//   single reference  the held-out dance's own sequence;
//   multi reference   it plus every training dance of the same type (the paper's likely protocol).
// Rows: the model on its own music; the model fed another song of the same type (the music-swap
// control: a model that listens must lose here); the bigram with the same decoding; the bigram
// sampled from its plain counts (temperature 1, every unit). Each is decoded greedily and with K
// seeded samples (mean and spread over the K corpus scores).
// It also scores style recognition: the type the model picks with --style auto, per held-out song.
#pragma once
#include <string>
#include <vector>

#include "apps/method/corpus.h"
#include "apps/method/stage1.h"
#include "nn/cau_predictor.h"

namespace choreo::method {

struct Stage1EvalOptions {
  int folds = 5;
  int samples = 5;                      // K seeded samples per dance and row
  double temperature = 0.7;             // the samples' decoding (as `choreo dance`)
  int top_k = 5;
  int length = 32;                      // training sequence length (steps)
  Stage1TrainOptions train;             // per-fold training; seed = the first fold's seed
  nn::CAUPredictorOptions model;        // vocab is set from the corpus
  double bigram_alpha = 0.01;
  bool repeat = false;                  // GenerateOptions::repeat for every row
  bool snap_to_beats = false;           // training windows centred on the tracked beats (make_sequences)
  bool baselines = false;               // also train the paper's non-recurrent and one-to-one models
};

struct BleuRow {
  std::string method;                   // "choreonet", "non-recurrent", "one-to-one", "bigram", "bigram (counts)"
  std::string music;                    // "own", "other song", "none"
  std::string decoding;                 // "greedy" or "sampled"
  std::vector<double> single_ref, multi_ref;  // corpus BLEU per run (1 for greedy, K for sampled)
  double mean(const std::vector<double>& v) const;
  double spread(const std::vector<double>& v) const;  // population standard deviation
};

struct HeldOutDance {
  std::string name, type, swap_song;    // swap_song: the other song used for the control
  bool swap_song_unseen = false;        // the swap song is held out in the same fold too
  int fold = 0, span_beats = 0, reference_units = 0;
  std::string style_auto;               // the type chosen with --style auto (infer_style, from the music)
  std::string style_first_unit;         // the type of the first unit decoded greedily with no style
  double val_nll = 0;                   // teacher-forced NLL of its sequence
};

struct Stage1EvalReport {
  Stage1EvalOptions options;
  std::vector<BleuRow> rows;
  std::vector<HeldOutDance> dances;
  std::vector<double> fold_train_nll, fold_val_nll;
  double style_accuracy = 0;            // share of held-out dances whose auto style is their type
  double style_accuracy_first_unit = 0; // the same for the first-unit rule
  double seconds = 0;
};

Stage1EvalReport evaluate_stage1_protocol(const Stage1Corpus& corpus, const Stage1EvalOptions& opt);

// The report as a Markdown section (tables of rows and the paper's Table 1 beside them), and as JSON.
std::string stage1_report_markdown(const Stage1EvalReport& r, const std::string& command);
std::string stage1_report_json(const Stage1EvalReport& r);

}  // namespace choreo::method
