// Stage 1: training the CAU predictor on expert dances and generating unit sequences for new music
// (see stage1.h for the scheme).
#include "apps/method/stage1.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <map>
#include <memory>
#include <stdexcept>

#include "apps/method/progress.h"
#include "audio/dbn_beats.h"
#include "audio/style_tempo.h"
#include "core/autograd.h"
#include "core/io.h"
#include "core/ops.h"
#include "core/optim.h"
#include "nn/checkpoint.h"

namespace choreo::method {

void music_window(const MusicMatrix& m, double center_s, int window, real* out) {
  const int C = m.channels;
  const int first = static_cast<int>(std::lround(center_s * 100.0)) - window / 2;
  for (int c = 0; c < C; ++c) {
    real* row = out + static_cast<size_t>(c) * window;
    for (int w = 0; w < window; ++w) {
      const int t = first + w;
      row[w] = (t >= 0 && t < m.frames) ? static_cast<real>(m.x[static_cast<size_t>(t) * C + c]) : real(0);
    }
  }
}

void music_window_augmented(const MusicMatrix& m, double center_s, int window, int semitones, double rate, real* out) {
  const int C = m.channels;
  const double center = center_s * 100.0;
  for (int w = 0; w < window; ++w) {
    const int t = static_cast<int>(std::lround(center + (w - window / 2) * rate));
    for (int c = 0; c < C; ++c) {
      // Channels 0..11 are the chroma bins (audio/features.h): a transposition rolls them.
      const int src = c < 12 ? (c + semitones) % 12 : c;
      out[static_cast<size_t>(c) * window + w] =
          (t >= 0 && t < m.frames) ? static_cast<real>(m.x[static_cast<size_t>(t) * C + src]) : real(0);
    }
  }
}

std::vector<TrainingSequence> make_sequences(const ExpertDance& d, const MusicMatrix& music, const Vocabulary& v,
                                             int length, const std::vector<double>* tracked_beats) {
  // The full teacher-forced sequence: n units + EOD.
  const double start = d.start_frame / 25.0, period = d.beat_period_s();
  std::vector<double> centers;
  std::vector<int> y_prev, target;
  int beat = 0, prev = v.sod();
  for (size_t i = 0; i < d.movements.size(); ++i) {
    const int tok = v.id_of(d.movements[i]);
    centers.push_back(start + beat * period);
    y_prev.push_back(prev);
    target.push_back(tok);
    prev = tok;
    beat += d.beats[i];
  }
  centers.push_back(start + beat * period);
  y_prev.push_back(prev);
  target.push_back(v.eod());
  if (tracked_beats && !tracked_beats->empty()) {
    for (double& c : centers) {
      auto it = std::lower_bound(tracked_beats->begin(), tracked_beats->end(), c);
      double best = it == tracked_beats->end() ? tracked_beats->back() : *it;
      if (it != tracked_beats->begin() && std::abs(*(it - 1) - c) < std::abs(best - c)) best = *(it - 1);
      if (std::abs(best - c) <= period / 2) c = best;
    }
  }

  std::vector<TrainingSequence> out;
  const int n = static_cast<int>(target.size());
  const int hop = std::max(1, length / 2);
  for (int s = 0;; s += hop) {
    const int e = std::min(n, s + length);
    TrainingSequence q;
    q.dance = d.name;
    q.music = &music;
    q.centers_s.assign(centers.begin() + s, centers.begin() + e);
    q.y_prev.assign(y_prev.begin() + s, y_prev.begin() + e);
    q.target.assign(target.begin() + s, target.begin() + e);
    out.push_back(std::move(q));
    if (e == n) break;
  }
  return out;
}

namespace {

constexpr int kIgnore = -100;

// Packs sequences [first, last) of `order` into windows [B, T, C, W], y_prev and targets (padded
// steps: target kIgnore). With `aug` (training), windows are augmented as its options say.
void make_batch(const std::vector<TrainingSequence>& seqs, const std::vector<int>& order, size_t first, size_t last,
                const nn::CAUPredictorOptions& o, Tensor& windows, std::vector<int>& y_prev, std::vector<int>& target,
                const Stage1TrainOptions* aug = nullptr, Generator* gen = nullptr) {
  const index_t B = static_cast<index_t>(last - first);
  index_t T = 0;
  for (size_t i = first; i < last; ++i) T = std::max<index_t>(T, static_cast<index_t>(seqs[static_cast<size_t>(order[i])].target.size()));
  windows = Tensor::zeros({B, T, o.in_channels, o.window});
  y_prev.assign(static_cast<size_t>(B * T), o.nil());
  target.assign(static_cast<size_t>(B * T), kIgnore);
  const index_t win = o.in_channels * o.window;
  for (index_t b = 0; b < B; ++b) {
    const TrainingSequence& q = seqs[static_cast<size_t>(order[first + static_cast<size_t>(b)])];
    const bool augment = aug && (aug->transpose || aug->stretch > 0 || aug->jitter_s > 0);
    const int semitones = augment && aug->transpose ? static_cast<int>(gen->randint(12)) : 0;
    const double rate = augment && aug->stretch > 0 ? 1 + aug->stretch * (2 * gen->uniform() - 1) : 1.0;
    for (size_t t = 0; t < q.target.size(); ++t) {
      real* dst = windows.data() + (b * T + static_cast<index_t>(t)) * win;
      if (!augment) {
        music_window(*q.music, q.centers_s[t], o.window, dst);
      } else {
        const double jitter = aug->jitter_s > 0 ? aug->jitter_s * (2 * gen->uniform() - 1) : 0.0;
        music_window_augmented(*q.music, q.centers_s[t] + jitter, o.window, semitones, rate, dst);
      }
      y_prev[static_cast<size_t>(b * T) + t] = q.y_prev[t];
      target[static_cast<size_t>(b * T) + t] = q.target[t];
    }
  }
}

}  // namespace

void evaluate_stage1(nn::CAUPredictor& model, const std::vector<TrainingSequence>& seqs, double* nll, double* acc,
                     double* top5) {
  NoGradGuard ng;
  const bool was_training = model.is_training();
  model.eval();
  double loss = 0;
  long n = 0, hit = 0, hit5 = 0;
  std::vector<int> order(seqs.size());
  std::iota(order.begin(), order.end(), 0);
  for (size_t s = 0; s < seqs.size(); s += 8) {
    const size_t e = std::min(seqs.size(), s + 8);
    Tensor windows;
    std::vector<int> y_prev, target;
    make_batch(seqs, order, s, e, model.options, windows, y_prev, target);
    Tensor logp = model.forward(windows, y_prev);
    const index_t V = model.options.vocab;
    const real* lp = logp.data();
    for (size_t i = 0; i < target.size(); ++i) {
      if (target[i] == kIgnore) continue;
      const real* row = lp + static_cast<index_t>(i) * V;
      loss -= row[target[i]];
      int better = 0;
      for (index_t k = 0; k < V; ++k) better += row[k] > row[target[i]];
      hit += better == 0;
      hit5 += better < 5;
      n++;
    }
  }
  model.train(was_training);
  *nll = n ? loss / n : 0;
  *acc = n ? double(hit) / n : 0;
  *top5 = n ? double(hit5) / n : 0;
}

Stage1Report train_stage1(nn::CAUPredictor& model, const std::vector<TrainingSequence>& train,
                          const std::vector<TrainingSequence>& val, const Stage1TrainOptions& opt) {
  if (train.empty()) throw std::runtime_error("stage 1: no training sequences");
  Generator gen(opt.seed ^ 0x5eedc0deULL);
  RMSpropOptions ro;
  ro.lr = opt.lr;
  ro.weight_decay = opt.weight_decay;
  RMSprop rms(model.named_parameters(), ro);
  model.train();
  Stage1Report rep;
  rep.train_sequences = static_cast<int>(train.size());
  rep.val_sequences = static_cast<int>(val.size());
  const size_t steps_per_epoch = (train.size() + static_cast<size_t>(opt.batch) - 1) / static_cast<size_t>(opt.batch);
  if (opt.patience > 0 && val.empty()) throw std::invalid_argument("stage 1: early stopping needs validation sequences");
  std::vector<std::vector<real>> best;  // the best epoch's parameters (early stopping)
  double best_nll = std::numeric_limits<double>::infinity(), best_acc = 0, best_top5 = 0;
  int since_best = 0;

  // The loop's position: epoch, next batch start within it, the epoch's loss so far, and the
  // random stream's offset when the epoch drew its order (to draw the same order again on resume).
  int first_epoch = 0;
  size_t first_batch = 0;
  double epoch_loss = 0;
  std::uint64_t epoch_rng = 0;
  long log_bytes = 0;
  const CheckpointPlan& ck = opt.checkpoint;
  // What the run trains on, so that a resume on other data is refused rather than silently different.
  std::uint64_t data_hash = kFnv1a64Start;
  for (const auto* set : {&train, &val})
    for (const TrainingSequence& q : *set) {
      data_hash = fnv1a64(q.centers_s.data(), q.centers_s.size() * sizeof(double), data_hash);
      data_hash = fnv1a64(q.target.data(), q.target.size() * sizeof(int), data_hash);
      data_hash = fnv1a64(q.y_prev.data(), q.y_prev.size() * sizeof(int), data_hash);
      data_hash = fnv1a64(q.music->x.data(), q.music->x.size() * sizeof(float), data_hash);
    }
  if (ck.resume) {
    nn::CheckpointInfo info = nn::load_checkpoint(ck.path, model, &rms);
    if (info.extra["data"] != hex64(data_hash))
      throw std::runtime_error(ck.path + ": the training data (or their split) differ from the checkpointed run's");
    gen.set_state(info.seed, info.rng_offset);
    model.dropout_noise().set_state(model.dropout_noise().seed(),
                                    static_cast<std::uint64_t>(extra_long(info, "dropout_rng", ck.path)));
    rep.steps = static_cast<int>(info.step);
    first_epoch = static_cast<int>(extra_long(info, "epoch", ck.path));
    first_batch = static_cast<size_t>(extra_long(info, "batch_start", ck.path));
    epoch_loss = extra_double(info, "epoch_loss", ck.path);
    epoch_rng = static_cast<std::uint64_t>(extra_long(info, "epoch_rng", ck.path));
    log_bytes = extra_long(info, "log_bytes", ck.path);
    rep.train_nll = extra_double(info, "train_nll", ck.path);
    rep.val_nll = extra_double(info, "val_nll", ck.path);
    rep.val_accuracy = extra_double(info, "val_top1", ck.path);
    rep.val_top5 = extra_double(info, "val_top5", ck.path);
    rep.epochs = static_cast<int>(extra_long(info, "epochs_done", ck.path));
    rep.best_epoch = static_cast<int>(extra_long(info, "best_epoch", ck.path));
    since_best = static_cast<int>(extra_long(info, "since_best", ck.path));
    best_nll = extra_double(info, "best_nll", ck.path);
    best_acc = extra_double(info, "best_top1", ck.path);
    best_top5 = extra_double(info, "best_top5", ck.path);
    for (const auto& [name, t] : info.tensors) best.emplace_back(t.data(), t.data() + t.numel());
    if (!best.empty() && best.size() != model.named_parameters().size())
      throw std::runtime_error(ck.path + ": checkpoint keeps " + std::to_string(best.size()) +
                               " best-epoch tensors for a model of " + std::to_string(model.named_parameters().size()));
    if (first_epoch >= opt.epochs || first_batch > train.size() || rep.steps < 0)
      throw std::runtime_error(ck.path + ": checkpoint position (epoch " + std::to_string(first_epoch) +
                               ") does not fit this run");
  }
  auto save = [&](int epoch, size_t next_batch) {
    nn::CheckpointInfo info{model.type(), model.options.to_json(), rep.steps, gen.seed(), gen.offset(), ck.extra, {}};
    auto put = [&](const char* k, const std::string& v) { info.extra[k] = v; };
    put("data", hex64(data_hash));
    put("epoch", std::to_string(epoch));
    put("batch_start", std::to_string(next_batch));
    put("epoch_loss", exact_text(epoch_loss));
    put("epoch_rng", std::to_string(epoch_rng));
    put("dropout_rng", std::to_string(model.dropout_noise().offset()));
    put("log_bytes", std::to_string(log_bytes));
    put("train_nll", exact_text(rep.train_nll));
    put("val_nll", exact_text(rep.val_nll));
    put("val_top1", exact_text(rep.val_accuracy));
    put("val_top5", exact_text(rep.val_top5));
    put("epochs_done", std::to_string(rep.epochs));
    put("best_epoch", std::to_string(rep.best_epoch));
    put("since_best", std::to_string(since_best));
    put("best_nll", exact_text(best_nll));
    put("best_top1", exact_text(best_acc));
    put("best_top5", exact_text(best_top5));
    const NamedTensors params = model.named_parameters();
    for (size_t k = 0; k < best.size(); ++k) {
      Tensor t = Tensor::empty(params[k].second.shape());
      std::copy(best[k].begin(), best[k].end(), t.data());
      info.tensors.emplace_back("best." + params[k].first, t);
    }
    nn::save_checkpoint(ck.path, model, &rms, info);
  };

  // The log continues where the checkpoint left it (lines written after it are written again).
  std::ofstream log;
  if (!opt.log_path.empty()) {
    if (ck.resume) {
      std::error_code ec;
      if (std::filesystem::file_size(opt.log_path, ec) < static_cast<std::uintmax_t>(log_bytes) || ec)
        throw std::runtime_error(opt.log_path + ": the training log is shorter than its checkpoint says (" +
                                 std::to_string(log_bytes) + " bytes)");
      std::filesystem::resize_file(opt.log_path, static_cast<std::uintmax_t>(log_bytes));
      log.open(opt.log_path, std::ios::app);
    } else {
      log.open(opt.log_path);
    }
    if (!log) throw std::runtime_error(opt.log_path + ": cannot write the training log");
  }
  const bool every_epoch = !val.empty() && (opt.patience > 0 || log.is_open());
  Progress progress("train cau", static_cast<long>(steps_per_epoch) * opt.epochs, rep.steps);
  if (ck.resume) progress.note("resuming " + ck.path + " at step " + std::to_string(rep.steps));
  for (int epoch = first_epoch; epoch < opt.epochs; ++epoch) {
    const bool resumed_epoch = ck.resume && epoch == first_epoch;
    const std::uint64_t now_rng = gen.offset();
    if (resumed_epoch) gen.set_state(gen.seed(), epoch_rng);  // draw the epoch's order again
    epoch_rng = gen.offset();
    std::vector<int> order = randperm(static_cast<int>(train.size()), gen);
    if (resumed_epoch) gen.set_state(gen.seed(), now_rng);
    if (!resumed_epoch) epoch_loss = 0;
    for (size_t s = resumed_epoch ? first_batch : 0; s < train.size(); s += static_cast<size_t>(opt.batch)) {
      const size_t e = std::min(train.size(), s + static_cast<size_t>(opt.batch));
      Tensor windows;
      std::vector<int> y_prev, target;
      make_batch(train, order, s, e, model.options, windows, y_prev, target, &opt, &gen);
      rms.zero_grad();
      Tensor logp = model.forward(windows, y_prev);
      Tensor loss = nll_loss(reshape(logp, Shape{logp.size(0) * logp.size(1), logp.size(2)}), target, kIgnore);
      loss.backward();
      clip_grad_norm(rms.params(), opt.clip);
      rms.step();
      epoch_loss += loss.item();
      rep.steps++;
      progress.tick("epoch " + std::to_string(epoch + 1) + "/" + std::to_string(opt.epochs), loss.item());
      if (ck.due(rep.steps)) save(epoch, e);
    }
    rep.train_nll = epoch_loss / static_cast<double>(steps_per_epoch);
    rep.epochs = epoch + 1;
    const bool evaluated = !val.empty() && (every_epoch || epoch + 1 == opt.epochs || (epoch + 1) % 10 == 0);
    if (evaluated) evaluate_stage1(model, val, &rep.val_nll, &rep.val_accuracy, &rep.val_top5);
    if (evaluated && (epoch + 1 == opt.epochs || (epoch + 1) % 10 == 0))
      progress.note("epoch " + std::to_string(epoch + 1) + ": train nll " + std::to_string(rep.train_nll) +
                    ", val nll " + std::to_string(rep.val_nll) + ", val top-1 " + std::to_string(rep.val_accuracy) +
                    ", top-5 " + std::to_string(rep.val_top5));
    if (log.is_open()) {
      log << "{\"epoch\": " << epoch + 1 << ", \"step\": " << rep.steps << ", \"train_nll\": " << rep.train_nll
          << ", \"val_nll\": ";
      if (evaluated) log << rep.val_nll; else log << "null";
      log << ", \"lr\": " << rms.lr() << "}\n" << std::flush;
      log_bytes = static_cast<long>(log.tellp());
    }
    if (opt.patience > 0) {
      if (rep.val_nll < best_nll) {
        best_nll = rep.val_nll, best_acc = rep.val_accuracy, best_top5 = rep.val_top5;
        rep.best_epoch = epoch + 1;
        since_best = 0;
        best.clear();
        for (const auto& [name, p] : model.named_parameters()) best.emplace_back(p.data(), p.data() + p.numel());
      } else if (++since_best >= opt.patience) {
        progress.note("early stop after epoch " + std::to_string(epoch + 1) + ": best val nll " +
                      std::to_string(best_nll) + " at epoch " + std::to_string(rep.best_epoch));
        break;
      }
    }
  }
  progress.done();
  if (opt.patience > 0 && !best.empty()) {
    NamedTensors params = model.named_parameters();  // handles sharing the parameters' storage
    for (size_t k = 0; k < params.size(); ++k) std::copy(best[k].begin(), best[k].end(), params[k].second.data());
    rep.val_nll = best_nll, rep.val_accuracy = best_acc, rep.val_top5 = best_top5;
  } else {
    rep.best_epoch = rep.epochs;
  }
  return rep;
}

namespace {
// Intro/outro poses (X-0-N) and types with fewer than kMinMoves allowed moves cannot carry a dance.
constexpr int kMinMoves = 5;
bool is_pose_tag(const std::string& tag) { return tag.find("-0-") != std::string::npos; }
}  // namespace

std::vector<GeneratedUnit> decode_units(const NextUnitScores& scores, const Vocabulary& vocab, int n_beats,
                                        const std::vector<bool>& allowed_in, const std::vector<int>& unit_beats,
                                        const GenerateOptions& opt) {
  const int V = vocab.size();
  if (static_cast<int>(allowed_in.size()) != V || static_cast<int>(unit_beats.size()) != V)
    throw std::invalid_argument("decode_units: allowed/unit_beats must cover the vocabulary");
  std::string style = opt.style;
  auto type_of = [&](int tok) { return vocab.tags[static_cast<size_t>(tok)].substr(0, 1); };
  // "X-0-N" units are the dataset's intro/outro poses: a dance may open with one, never repeat them.
  auto is_pose = [&](int tok) { return is_pose_tag(vocab.tags[static_cast<size_t>(tok)]); };
  // A style can be danced only if enough of its moves are allowed (with a motion pack: the waltz
  // clips, in the dataset's missing 20.c3d, are absent, so only its two poses remain).
  std::map<std::string, int> moves_per_style;
  for (int tok = 0; tok < V; ++tok)
    if (vocab.is_cau(tok) && allowed_in[static_cast<size_t>(tok)] && !is_pose(tok)) moves_per_style[type_of(tok)]++;
  if (style != "auto" && moves_per_style[style] < kMinMoves)
    throw std::runtime_error("style " + style + ": only " + std::to_string(moves_per_style[style]) +
                             " moves of that dance type can be chosen (need " + std::to_string(kMinMoves) +
                             "; a motion pack or --include/--exclude limits them)");
  Generator gen(opt.seed);
  std::vector<GeneratedUnit> out;
  std::vector<double> logp(static_cast<size_t>(V));
  int prev = vocab.sod();
  int b = 0;
  while (b < n_beats - 1) {
    scores(b, prev, logp);
    // Candidates: allowed CAUs of the style that fit in the remaining beats.
    std::vector<std::pair<double, int>> cand;
    for (int tok = 0; tok < V; ++tok) {
      if (!vocab.is_cau(tok) || !allowed_in[static_cast<size_t>(tok)]) continue;
      if (style != "auto" && type_of(tok) != style) continue;
      if (style == "auto" && moves_per_style[type_of(tok)] < kMinMoves) continue;
      if ((tok == prev && !opt.repeat) || (is_pose(tok) && !out.empty())) continue;
      const int nb = unit_beats[static_cast<size_t>(tok)];
      if (nb <= 0 || b + nb > n_beats - 1) continue;  // the unit's last beat must be a tracked beat
      cand.push_back({logp[static_cast<size_t>(tok)], tok});
    }
    if (cand.empty()) break;  // nothing fits the remaining beats: the dance ends
    std::sort(cand.begin(), cand.end(), [](auto& x, auto& y) { return x.first > y.first || (x.first == y.first && x.second < y.second); });
    int pick = cand[0].second;
    if (opt.temperature > 0 && opt.top_k > 1) {
      const size_t k = std::min(cand.size(), static_cast<size_t>(opt.top_k));
      std::vector<double> w(k);
      for (size_t i = 0; i < k; ++i) w[i] = std::exp((cand[i].first - cand[0].first) / opt.temperature);
      const double total = std::accumulate(w.begin(), w.end(), 0.0);
      double u = gen.uniform() * total;
      for (size_t i = 0; i < k; ++i) {
        if (u < w[i] || i + 1 == k) {
          pick = cand[i].second;
          break;
        }
        u -= w[i];
      }
    }
    if (style == "auto") style = type_of(pick);
    GeneratedUnit g;
    g.tag = vocab.tags[static_cast<size_t>(pick)];
    g.token = pick;
    g.first_beat = b;
    g.beats = unit_beats[static_cast<size_t>(pick)];
    out.push_back(g);
    b += g.beats;
    prev = pick;
  }
  return out;
}

std::string infer_style(nn::CAUPredictor& model, const Vocabulary& vocab, const MusicMatrix& music,
                        const std::vector<double>& beats, const std::vector<bool>& allowed) {
  NoGradGuard ng;
  model.eval();
  const int V = vocab.size();
  std::map<std::string, int> moves;
  for (int t = 0; t < vocab.sod(); ++t)
    if (allowed[static_cast<size_t>(t)] && !is_pose_tag(vocab.tags[static_cast<size_t>(t)]))
      moves[vocab.tags[static_cast<size_t>(t)].substr(0, 1)]++;
  const int n = static_cast<int>(beats.size()), windows = std::min(64, n);
  if (windows == 0) return "";
  Tensor batch = Tensor::empty({windows, model.options.in_channels, model.options.window});
  const index_t per = model.options.in_channels * model.options.window;
  for (int w = 0; w < windows; ++w)
    music_window(music, beats[static_cast<size_t>(static_cast<long>(w) * n / windows)], model.options.window,
                 batch.data() + w * per);
  Tensor m = model.encode(batch);
  std::vector<int> sod(static_cast<size_t>(windows), vocab.sod());
  Tensor logp = model.step(m, sod, Tensor()).first;  // [windows, V]
  std::map<std::string, double> mass;
  for (int w = 0; w < windows; ++w)
    for (int t = 0; t < vocab.sod(); ++t)
      if (allowed[static_cast<size_t>(t)]) mass[vocab.tags[static_cast<size_t>(t)].substr(0, 1)] += std::exp(logp.data()[w * V + t]);
  return choose_style(mass, moves, audio::tempo_from_beats(beats));
}

std::string choose_style(const std::map<std::string, double>& mass, const std::map<std::string, int>& moves,
                         double bpm) {
  auto can_dance = [&](const std::string& type) {
    auto it = moves.find(type);
    return it != moves.end() && it->second >= kMinMoves;
  };
  auto tempo_fits = [&](const std::string& type) {
    try {
      const audio::TempoRange r = audio::style_tempo_range(type);
      return bpm >= r.min_bpm && bpm <= r.max_bpm;
    } catch (const std::invalid_argument&) {
      return true;  // a type without a known range is never ruled out by the tempo
    }
  };
  bool any_fits = false;
  for (const auto& [type, x] : mass) any_fits = any_fits || (can_dance(type) && tempo_fits(type));
  std::string best;
  for (const auto& [type, x] : mass)
    if (can_dance(type) && (!any_fits || tempo_fits(type)) && (best.empty() || x > mass.at(best))) best = type;
  return best;
}

std::vector<bool> restrict_units(const Vocabulary& vocab, std::vector<bool> allowed,
                                 const std::vector<std::string>& include, const std::vector<std::string>& exclude) {
  auto id = [&](const std::string& tag) {
    auto it = vocab.ids.find(tag);
    if (it == vocab.ids.end() || !vocab.is_cau(it->second))
      throw std::invalid_argument("'" + tag + "' is not a CAU of the model's vocabulary");
    return it->second;
  };
  if (!include.empty()) {
    std::vector<bool> only(allowed.size(), false);
    for (const std::string& t : include) only[static_cast<size_t>(id(t))] = allowed[static_cast<size_t>(id(t))];
    allowed = only;
  }
  for (const std::string& t : exclude) allowed[static_cast<size_t>(id(t))] = false;
  return allowed;
}

NextUnitScores predictor_scores(nn::CAUPredictor& model, const MusicMatrix& music, const std::vector<double>& beats) {
  model.eval();
  // The GRU state and the window buffer live as long as the scorer (shared by its copies).
  struct State {
    Tensor h, window;
  };
  auto st = std::make_shared<State>();
  st->window = Tensor::empty({1, model.options.in_channels, model.options.window});
  return [&model, &music, &beats, st](int b, int prev, std::vector<double>& logp) {
    NoGradGuard ng;
    music_window(music, beats[static_cast<size_t>(b)], model.options.window, st->window.data());
    Tensor m = model.encode(st->window);
    auto [lp, h_next] = model.step(m, {prev}, st->h);
    st->h = h_next;
    for (size_t t = 0; t < logp.size(); ++t) logp[t] = static_cast<double>(lp.data()[t]);
  };
}

std::vector<GeneratedUnit> generate_units(nn::CAUPredictor& model, const Vocabulary& vocab, const MusicMatrix& music,
                                          const std::vector<double>& beats, const std::vector<bool>& allowed,
                                          const std::vector<int>& unit_beats, const GenerateOptions& opt) {
  NoGradGuard ng;
  model.eval();
  if (model.options.vocab != vocab.size())
    throw std::invalid_argument("generate_units: the model predicts " + std::to_string(model.options.vocab) +
                                " units, the vocabulary has " + std::to_string(vocab.size()));
  const NextUnitScores scores = predictor_scores(model, music, beats);
  GenerateOptions o = opt;
  if (o.style == "auto") {
    o.style = infer_style(model, vocab, music, beats, allowed);
    if (o.style.empty())
      throw std::runtime_error("no dance type has " + std::to_string(kMinMoves) + " moves left to choose from");
  }
  return decode_units(scores, vocab, static_cast<int>(beats.size()), allowed, unit_beats, o);
}

}  // namespace choreo::method
