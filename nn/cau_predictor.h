// CAUPredictor — ChoreoNet's choreographic-action-unit predictor (Ye et al. 2020, §5.1, §6.1), the
// same architecture and parameter names as the PyTorch reference (peers/torch_ref/cau_model.py):
//
//   enc   local music encoder over one 10 s window [14, 1000] (12 chroma + beat + onset, 100 fps):
//         5 × [Conv1d(k5, stride 2, pad 2) + ReLU], channels 14→32→32→64→64→64,
//         length 1000→500→250→125→63→32; flatten 64·32 = 2048 → Linear(2048, 64) + ReLU = m_t
//   emb   Embedding(167, 128): 164 CAUs + SOD, EOD, NIL (ids V−3, V−2, V−1)
//   fuse  Linear(192, 192) + ReLU on [m_t, emb(y_{t−1})]
//   gru   GRU(192 → 64), batch-first
//   out   Linear(64, 167) → log_softmax
//
// Dims: B sequences, T CAU steps, C = 14 feature channels, W = 1000 window frames, M = 64, E = 128,
// H = 64 hidden, V = vocabulary.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/rng.h"
#include "nn/gru.h"
#include "nn/layers.h"

namespace choreo::nn {

struct CAUPredictorOptions {
  int in_channels = 14;                        // C
  int window = 1000;                           // W, frames per window
  std::vector<int> enc_channels{32, 32, 64, 64, 64};
  int kernel = 5, stride = 2;                  // padding = kernel / 2
  int m_dim = 64;                              // M
  int emb_dim = 128;                           // E
  int hidden = 64;                             // H
  int vocab = 167;                             // V = CAUs + SOD, EOD, NIL
  // Inverted dropout (training only) on the music code m_t, the unit embedding and the GRU output;
  // 0 = none, as in the paper. Written into the config JSON only when non-zero.
  double dropout = 0;
  // The decoder after the fusion: "gru" (ChoreoNet); the paper's two baselines are "mlp" (the
  // non-recurrent model: [m_t, emb(y_{t−1})] → Linear(F, H) + ReLU, no state) and "music" (the
  // one-to-one model: m_t alone → Linear(M, H) + ReLU, no previous unit). Written into the config
  // JSON only when not "gru".
  std::string decoder = "gru";
  int sod() const { return vocab - 3; }
  int eod() const { return vocab - 2; }
  int nil() const { return vocab - 1; }
  int enc_out_length() const;                  // 32 for the defaults
  void validate() const;                       // throws std::invalid_argument naming the option
  // Parameters the model these options describe holds (validated options; no allocation), so a
  // loader can compare a file's options with its tensors before building a model that size.
  std::int64_t parameter_count() const;
  std::string to_json() const;
  static CAUPredictorOptions from_json(const std::string& json);  // throws on a bad/missing field
};

class MusicEncoder : public Module {
 public:
  MusicEncoder(const CAUPredictorOptions& o, Generator& gen);
  Tensor forward(const Tensor& windows) override;  // [N, C, W] -> [N, M]
  std::shared_ptr<Sequential> convs, mlp;
  index_t flat_dim;
};

class CAUPredictor : public Module {
 public:
  CAUPredictor(CAUPredictorOptions o, Generator& gen);

  // Ids are taken as an IdSpan (core/ops.h): a std::vector<int> or a braced list like {y}, without
  // building a vector each step.
  // Teacher-forced: windows [B, T, C, W], y_prev B·T ids (row-major [B, T]) -> log-probs [B, T, V].
  Tensor forward(const Tensor& windows, IdSpan y_prev);
  // windows [N, C, W] -> m [N, M]
  Tensor encode(const Tensor& windows);
  // One autoregressive step: m_t [B, M], y_prev B ids, h [1, B, H] or undefined (zeros)
  // -> (log-probs [B, V], h' [1, B, H]).
  std::pair<Tensor, Tensor> step(const Tensor& m_t, IdSpan y_prev, const Tensor& h);

  CAUPredictorOptions options;
  std::shared_ptr<MusicEncoder> enc;
  std::shared_ptr<Embedding> emb;
  std::shared_ptr<Sequential> fuse;
  std::shared_ptr<GRU> gru;         // decoder "gru"
  std::shared_ptr<Sequential> dec;  // decoders "mlp" and "music"
  std::shared_ptr<Linear> out;

  // The dropout noise stream's state, for training checkpoints (a resumed run must draw the same masks).
  Generator& dropout_noise() { return noise_; }

 private:
  Tensor drop(const Tensor& x);  // dropout with the model's own noise stream
  Generator noise_;
  // [B, T, M] and [B, T, E] -> fused [B, T, M+E]
  Tensor fuse_inputs(const Tensor& m, IdSpan y_prev, index_t B, index_t T);
};

}  // namespace choreo::nn
