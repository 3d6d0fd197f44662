// CAUPredictor: construction in the reference's registration order (so init draws and state-dict
// order match), the teacher-forced forward and the single-step decoder.
#include "nn/cau_predictor.h"

#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/json_fields.h"

namespace choreo::nn {

namespace {

void need(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("CAUPredictorOptions: " + what);
}
}  // namespace

int CAUPredictorOptions::enc_out_length() const {
  int L = window;
  for (size_t i = 0; i < enc_channels.size(); ++i) L = (L + 2 * (kernel / 2) - kernel) / stride + 1;
  return L;
}

void CAUPredictorOptions::validate() const {
  need(in_channels > 0 && in_channels <= 4096, "in_channels must be in [1, 4096]");
  need(window > 0 && window <= 1000000, "window must be in [1, 1e6]");
  need(!enc_channels.empty() && enc_channels.size() <= 32, "enc_channels needs 1..32 layers");
  for (int c : enc_channels) need(c > 0 && c <= 4096, "enc_channels entries must be in [1, 4096]");
  need(kernel > 0 && kernel % 2 == 1 && kernel <= 63, "kernel must be odd, in [1, 63]");
  need(stride > 0 && stride <= 16, "stride must be in [1, 16]");
  need(m_dim > 0 && m_dim <= 4096 && emb_dim > 0 && emb_dim <= 4096 && hidden > 0 && hidden <= 4096,
       "m_dim, emb_dim and hidden must be in [1, 4096]");
  need(vocab >= 4 && vocab <= 100000, "vocab must hold at least one CAU plus SOD, EOD, NIL, and at most 100000 units");
  need(dropout >= 0 && dropout < 1, "dropout must be in [0, 1)");
  need(decoder == "gru" || decoder == "mlp" || decoder == "music", "decoder must be gru, mlp or music");
  need(enc_out_length() > 0, "window too short for the encoder");
}

std::int64_t CAUPredictorOptions::parameter_count() const {
  validate();
  // The constructor below, layer by layer (every layer has a bias).
  std::int64_t n = 0, cin = in_channels;
  for (int c : enc_channels) {
    n += cin * c * kernel + c;  // Conv1d
    cin = c;
  }
  const std::int64_t M = m_dim, E = emb_dim, H = hidden, V = vocab, F = M + E;
  n += cin * enc_out_length() * M + M;  // the encoder's Linear on the flattened features
  if (decoder != "music") n += V * E + F * F + F;  // Embedding, fuse Linear
  if (decoder == "gru") n += 3 * H * F + 3 * H * H + 6 * H;
  else n += (decoder == "music" ? M : F) * H + H;
  return n + H * V + V;  // out
}

std::string CAUPredictorOptions::to_json() const {
  nlohmann::json j{{"in_channels", in_channels}, {"window", window}, {"enc_channels", enc_channels},
                   {"kernel", kernel},           {"stride", stride}, {"m_dim", m_dim},
                   {"emb_dim", emb_dim},         {"hidden", hidden}, {"vocab", vocab}};
  if (dropout != 0) j["dropout"] = dropout;
  if (decoder != "gru") j["decoder"] = decoder;
  return j.dump();
}

CAUPredictorOptions CAUPredictorOptions::from_json(const std::string& s) {
  CAUPredictorOptions o;
  try {
    // Each field read as an integer of at most 2^20 before validate() checks what it means.
    constexpr int kBig = 1 << 20;
    const nlohmann::json j = json_parse_object(s);
    o.in_channels = static_cast<int>(json_int(j, "in_channels", 0, kBig));
    o.window = static_cast<int>(json_int(j, "window", 0, kBig));
    o.enc_channels = json_int_list(j, "enc_channels", 0, kBig);
    o.kernel = static_cast<int>(json_int(j, "kernel", 0, kBig));
    o.stride = static_cast<int>(json_int(j, "stride", 0, kBig));
    o.m_dim = static_cast<int>(json_int(j, "m_dim", 0, kBig));
    o.emb_dim = static_cast<int>(json_int(j, "emb_dim", 0, kBig));
    o.hidden = static_cast<int>(json_int(j, "hidden", 0, kBig));
    o.vocab = static_cast<int>(json_int(j, "vocab", 0, kBig));
    if (j.contains("dropout")) o.dropout = json_number(j, "dropout", 0, 1);
    if (j.contains("decoder")) o.decoder = json_string(j, "decoder");
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("CAU predictor options: ") + e.what());
  }
  o.validate();
  return o;
}

MusicEncoder::MusicEncoder(const CAUPredictorOptions& o, Generator& gen) : Module("MusicEncoder") {
  convs = register_module("convs", std::make_shared<Sequential>());
  int cin = o.in_channels;
  for (int c : o.enc_channels) {
    convs->push_back(std::make_shared<Conv1d>(Conv1dOptions(cin, c, o.kernel).stride(o.stride).padding(o.kernel / 2), gen));
    convs->push_back(std::make_shared<ReLU>());
    cin = c;
  }
  flat_dim = static_cast<index_t>(cin) * o.enc_out_length();
  mlp = register_module("mlp", std::make_shared<Sequential>(std::initializer_list<std::shared_ptr<Module>>{
                                   std::make_shared<Linear>(LinearOptions(flat_dim, o.m_dim), gen), std::make_shared<ReLU>()}));
}

Tensor MusicEncoder::forward(const Tensor& x) {
  Tensor h = convs->forward(x);               // [N, C_last, L_out]
  h = reshape(h, {h.size(0), flat_dim});      // flatten(1)
  return mlp->forward(h);                     // [N, M]
}

// The dropout stream is seeded from the initialiser's seed without drawing from it, so the initial
// weights do not depend on whether dropout is on.
CAUPredictor::CAUPredictor(CAUPredictorOptions o, Generator& gen)
    : Module("CAUPredictor"), options(std::move(o)), noise_(gen.seed() ^ 0xd50d50d5ULL) {
  options.validate();
  const auto& op = options;
  enc = register_module("enc", std::make_shared<MusicEncoder>(op, gen));
  const int F = op.m_dim + op.emb_dim;
  if (op.decoder != "music") {  // the one-to-one baseline never sees the previous unit
    emb = register_module("emb", std::make_shared<Embedding>(EmbeddingOptions(op.vocab, op.emb_dim), gen));
    fuse = register_module("fuse", std::make_shared<Sequential>(std::initializer_list<std::shared_ptr<Module>>{
                                       std::make_shared<Linear>(LinearOptions(F, F), gen), std::make_shared<ReLU>()}));
  }
  if (op.decoder == "gru") {
    gru = register_module("gru", std::make_shared<GRU>(GRUOptions(F, op.hidden), gen));
  } else {
    const int in = op.decoder == "music" ? op.m_dim : F;
    dec = register_module("dec", std::make_shared<Sequential>(std::initializer_list<std::shared_ptr<Module>>{
                                     std::make_shared<Linear>(LinearOptions(in, op.hidden), gen), std::make_shared<ReLU>()}));
  }
  out = register_module("out", std::make_shared<Linear>(LinearOptions(op.hidden, op.vocab), gen));
}

Tensor CAUPredictor::encode(const Tensor& windows) {
  if (windows.dim() != 3 || windows.size(1) != options.in_channels || windows.size(2) != options.window)
    throw std::invalid_argument("CAUPredictor::encode: windows must be [N, " + std::to_string(options.in_channels) + ", " +
                                std::to_string(options.window) + "], got " + windows.shape().str());
  return enc->forward(windows);
}

Tensor CAUPredictor::drop(const Tensor& x) {
  return options.dropout > 0 && is_training() ? dropout(x, static_cast<real>(options.dropout), noise_, true) : x;
}

Tensor CAUPredictor::fuse_inputs(const Tensor& m, IdSpan y_prev, index_t B, index_t T) {
  for (int y : y_prev)
    if (y < 0 || y >= options.vocab)
      throw std::invalid_argument("CAUPredictor: token id " + std::to_string(y) + " outside [0, " +
                                  std::to_string(options.vocab) + ")");
  Tensor e = drop(emb->forward(y_prev, {B, T}));        // [B, T, E]
  return fuse->forward(concat({drop(m), e}, 2));        // [B, T, M+E]
}

Tensor CAUPredictor::forward(const Tensor& windows, IdSpan y_prev) {
  if (windows.dim() != 4 || windows.size(2) != options.in_channels || windows.size(3) != options.window)
    throw std::invalid_argument("CAUPredictor: windows must be [B, T, " + std::to_string(options.in_channels) + ", " +
                                std::to_string(options.window) + "], got " + windows.shape().str());
  const index_t B = windows.size(0), T = windows.size(1);
  if (static_cast<index_t>(y_prev.size()) != B * T)
    throw std::invalid_argument("CAUPredictor: " + std::to_string(y_prev.size()) + " previous tokens for " +
                                std::to_string(B) + "×" + std::to_string(T) + " steps");
  Tensor m = enc->forward(reshape(windows, {B * T, options.in_channels, options.window}));  // [B·T, M]
  Tensor h;                                                                                // [B, T, H]
  if (options.decoder == "music") {
    h = dec->forward(reshape(drop(m), {B, T, options.m_dim}));
  } else {
    Tensor z = fuse_inputs(reshape(m, {B, T, options.m_dim}), y_prev, B, T);               // [B, T, F]
    h = gru ? gru->forward(z, Tensor()).first : dec->forward(z);
  }
  return log_softmax(out->forward(drop(h)), -1);                                                 // [B, T, V]
}

std::pair<Tensor, Tensor> CAUPredictor::step(const Tensor& m_t, IdSpan y_prev, const Tensor& h) {
  if (m_t.dim() != 2 || m_t.size(1) != options.m_dim)
    throw std::invalid_argument("CAUPredictor::step: m_t must be [B, " + std::to_string(options.m_dim) + "], got " +
                                m_t.shape().str());
  const index_t B = m_t.size(0);
  if (static_cast<index_t>(y_prev.size()) != B)
    throw std::invalid_argument("CAUPredictor::step: " + std::to_string(y_prev.size()) + " previous tokens for batch " +
                                std::to_string(B));
  if (!gru) {  // the stateless decoders
    Tensor in = options.decoder == "music" ? m_t : reshape(fuse_inputs(reshape(m_t, {B, 1, options.m_dim}), y_prev, B, 1),
                                                          {B, options.m_dim + options.emb_dim});
    return {log_softmax(out->forward(dec->forward(in)), -1), h};
  }
  Tensor z = fuse_inputs(reshape(m_t, {B, 1, options.m_dim}), y_prev, B, 1);  // [B, 1, F]
  auto [o, hn] = gru->forward(z, h);                                          // [B, 1, H], [1, B, H]
  Tensor logp = log_softmax(out->forward(reshape(o, {B, options.hidden})), -1);
  return {logp, hn};
}

}  // namespace choreo::nn
