// The ChoreoNet method (Ye et al., ACM MM 2020) as a library, step by step. Each step is a plain
// function of the header named beside it; the `choreo` commands in apps/ only parse arguments,
// call these steps and write their output. docs/method.md walks through them with the paper.
//
// Data
//   load_stage1_corpus, hold_out_last_of_each_type, stratified_folds     corpus.h
//   load_expert_dances, load_cau_tags, Vocabulary                         choreography.h
//   analyse_song  (audio → 14 × 100 fps features, beats, tempo; cached)   song_features.h
//
// Stage 1 — music → CAU sequence
//   music_window      the 10 s window [C, W] centred on a beat           stage1.h
//   make_sequences    an expert dance → teacher-forced training steps    stage1.h
//   train_stage1, evaluate_stage1                                        stage1.h
//   generate_units    walk the song's beats, pick the next unit          stage1.h
//   save_stage1_model, load_stage1_model (weights + vocabulary)          stage1_weights.h
//
// Stage 2 — CAU sequence → motion
//   units_with_motion, perform_units (warp, root-align, stitch, fill)    perform.h
//   motion_window, write_gap   motion ↔ the inpainting nets' tensors     stage2.h
//   load_captures, train_inpaint, evaluate_inpaint, inpaint_transitions  stage2.h
//   save_inpaint_models, load_inpaint_models                             stage2_weights.h
//
// Stage 2 — measured against linear blending
//   evaluate_gaps (ground-truth gaps of held-out captures),              eval_stage2.h
//   evaluate_real_transitions, dance_beat_alignment,
//   train_motion_features (the FID feature extractor), inpaint_gaps
//
// Long work reports on stderr through Progress (progress.h).
#pragma once

#include "apps/method/choreography.h"
#include "apps/method/corpus.h"
#include "apps/method/eval_stage2.h"
#include "apps/method/perform.h"
#include "apps/method/progress.h"
#include "apps/method/song_features.h"
#include "apps/method/stage1.h"
#include "apps/method/stage1_weights.h"
#include "apps/method/stage2.h"
#include "apps/method/stage2_weights.h"
