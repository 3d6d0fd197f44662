// See eval_stage1.h.
#include "apps/method/eval_stage1.h"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "apps/method/bigram.h"
#include "apps/method/bleu.h"

namespace choreo::method {

double BleuRow::mean(const std::vector<double>& v) const {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

double BleuRow::spread(const std::vector<double>& v) const {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return v.empty() ? 0 : std::sqrt(s / static_cast<double>(v.size()));
}

namespace {

int nearest_beat(const std::vector<double>& beats, double t) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(beats.size()); ++i)
    if (std::abs(beats[static_cast<size_t>(i)] - t) < std::abs(beats[static_cast<size_t>(best)] - t)) best = i;
  return best;
}

// The tracked beats from the one nearest the expert's start to the one nearest its end; with
// `n_beats` > 0, that many beats from the start instead (as far as the song goes).
std::vector<double> span_beats(const SongInput& song, const ExpertDance& d, int n_beats = 0) {
  if (song.beats.empty()) return {};
  const int first = nearest_beat(song.beats, d.start_frame / 25.0);
  int last = n_beats > 0 ? first + n_beats - 1 : nearest_beat(song.beats, d.end_frame / 25.0);
  last = std::min(last, static_cast<int>(song.beats.size()) - 1);
  if (last <= first) return {};
  return std::vector<double>(song.beats.begin() + first, song.beats.begin() + last + 1);
}

TagSequence tags_of(const std::vector<GeneratedUnit>& units) {
  TagSequence t;
  for (const GeneratedUnit& u : units) t.push_back(u.tag);
  return t;
}

// A row's candidates: [run][held-out dance].
struct RowCandidates {
  BleuRow row;
  std::vector<std::vector<TagSequence>> runs;
};

}  // namespace

Stage1EvalReport evaluate_stage1_protocol(const Stage1Corpus& corpus, const Stage1EvalOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const Vocabulary& vocab = corpus.vocab;
  const int V = vocab.size(), K = opt.samples;
  if (K < 1) throw std::invalid_argument("eval-cau: need at least one sample");
  std::vector<const ExpertDance*> dances;
  for (const DanceWithMusic& d : corpus.with_music) dances.push_back(&d.dance);
  const int n = static_cast<int>(dances.size());
  const std::vector<int> fold = stratified_folds(dances, opt.folds);
  std::vector<int> unit_beats(static_cast<size_t>(V), 0);
  std::vector<bool> allowed(static_cast<size_t>(V), false);
  for (int t = 0; t < vocab.sod(); ++t) {
    auto it = corpus.unit_beats.find(vocab.tags[static_cast<size_t>(t)]);
    unit_beats[static_cast<size_t>(t)] = it == corpus.unit_beats.end() ? 0 : it->second;
    allowed[static_cast<size_t>(t)] = true;
  }

  Stage1EvalReport rep;
  rep.options = opt;
  std::vector<RowCandidates> rows;
  auto add_row = [&](const std::string& method, const std::string& music, const std::string& decoding) {
    RowCandidates r;
    r.row.method = method;
    r.row.music = music;
    r.row.decoding = decoding;
    r.runs.assign(decoding == "greedy" ? 1 : static_cast<size_t>(K), std::vector<TagSequence>(static_cast<size_t>(n)));
    rows.push_back(std::move(r));
    return rows.size() - 1;
  };
  const size_t own_g = add_row("choreonet", "own", "greedy"), own_s = add_row("choreonet", "own", "sampled");
  const size_t swap_g = add_row("choreonet", "other song", "greedy"), swap_s = add_row("choreonet", "other song", "sampled");
  const size_t bi_g = add_row("bigram", "none", "greedy"), bi_s = add_row("bigram", "none", "sampled");
  const size_t bc_s = add_row("bigram (counts)", "none", "sampled");
  // The paper's baselines: the same encoder and budget, another decoder.
  struct Baseline {
    const char* name;
    const char* decoder;
    size_t greedy, sampled;
  };
  std::vector<Baseline> baselines;
  if (opt.baselines)
    for (auto [name, decoder] : {std::pair{"non-recurrent", "mlp"}, std::pair{"one-to-one", "music"}})
      baselines.push_back({name, decoder, add_row(name, "own", "greedy"), add_row(name, "own", "sampled")});
  std::vector<std::vector<TagSequence>> single_ref(static_cast<size_t>(n)), multi_ref(static_cast<size_t>(n));
  rep.dances.resize(static_cast<size_t>(n));

  for (int f = 0; f < opt.folds; ++f) {
    std::vector<const ExpertDance*> train_dances;
    std::vector<int> test, train_idx;
    for (int i = 0; i < n; ++i) {
      if (fold[static_cast<size_t>(i)] == f) test.push_back(i);
      else train_dances.push_back(dances[static_cast<size_t>(i)]), train_idx.push_back(i);
    }
    // Early stopping looks at an inner split of the training dances (the last of each type), never
    // at the fold's held-out dances, whose sequences only report their NLL at the end.
    const std::vector<bool> inner = opt.train.patience > 0 ? hold_out_last_of_each_type(train_dances)
                                                           : std::vector<bool>(train_dances.size(), false);
    std::vector<TrainingSequence> train, inner_val, val;
    for (size_t k = 0; k < train_idx.size(); ++k) {
      const DanceWithMusic& d = corpus.with_music[static_cast<size_t>(train_idx[k])];
      auto seqs = make_sequences(d.dance, d.song.music, vocab, opt.length, opt.snap_to_beats ? &d.song.beats : nullptr);
      (inner[k] ? inner_val : train).insert((inner[k] ? inner_val : train).end(), seqs.begin(), seqs.end());
    }
    for (int i : test) {
      const DanceWithMusic& d = corpus.with_music[static_cast<size_t>(i)];
      auto seqs = make_sequences(d.dance, d.song.music, vocab, opt.length);
      val.insert(val.end(), seqs.begin(), seqs.end());
    }
    std::cerr << "eval-cau: fold " << f + 1 << "/" << opt.folds << ": " << train_dances.size() << " training dances, "
              << test.size() << " held out\n";
    nn::CAUPredictorOptions mo = opt.model;
    mo.vocab = V;
    Stage1TrainOptions to = opt.train;
    to.seed = opt.train.seed + static_cast<std::uint64_t>(f);
    Generator init(to.seed);
    nn::CAUPredictor model(mo, init);
    Stage1Report tr = train_stage1(model, train, inner_val, to);
    rep.fold_train_nll.push_back(tr.train_nll);
    double vn = 0, va = 0, v5 = 0;
    evaluate_stage1(model, val, &vn, &va, &v5);
    rep.fold_val_nll.push_back(vn);
    const BigramModel bigram(vocab, train_dances, opt.bigram_alpha);
    std::vector<std::unique_ptr<nn::CAUPredictor>> baseline_models;
    for (const Baseline& b : baselines) {
      nn::CAUPredictorOptions bo = mo;
      bo.decoder = b.decoder;
      Generator binit(to.seed);
      baseline_models.push_back(std::make_unique<nn::CAUPredictor>(bo, binit));
      train_stage1(*baseline_models.back(), train, inner_val, to);
    }

    for (int i : test) {
      const DanceWithMusic& d = corpus.with_music[static_cast<size_t>(i)];
      HeldOutDance& h = rep.dances[static_cast<size_t>(i)];
      h.name = d.dance.name;
      h.type = d.dance.type;
      h.fold = f;
      double dn = 0, da = 0, d5 = 0;
      evaluate_stage1(model, make_sequences(d.dance, d.song.music, vocab, opt.length), &dn, &da, &d5);
      h.val_nll = dn;
      const TagSequence ref = cau_tokens(d.dance.movements, vocab);
      h.reference_units = static_cast<int>(ref.size());
      single_ref[static_cast<size_t>(i)] = {ref};
      multi_ref[static_cast<size_t>(i)] = {ref};
      for (const ExpertDance* t : train_dances)
        if (t->type == d.dance.type) multi_ref[static_cast<size_t>(i)].push_back(cau_tokens(t->movements, vocab));

      const std::vector<double> beats = span_beats(d.song, d.dance);
      h.span_beats = static_cast<int>(beats.size());
      // The music-swap partner: another song of the type, unseen in training if the fold has one.
      int partner = -1;
      for (int j : test)
        if (j != i && dances[static_cast<size_t>(j)]->type == d.dance.type && partner < 0) partner = j;
      h.swap_song_unseen = partner >= 0;
      for (int j = 0; j < n && partner < 0; ++j)
        if (j != i && dances[static_cast<size_t>(j)]->type == d.dance.type) partner = j;
      const DanceWithMusic* other = partner >= 0 ? &corpus.with_music[static_cast<size_t>(partner)] : nullptr;
      h.swap_song = other ? other->dance.name : "";
      const std::vector<double> other_beats = other ? span_beats(other->song, other->dance, h.span_beats) : std::vector<double>{};

      GenerateOptions g;
      g.style = d.dance.type;
      g.temperature = 0;
      g.repeat = opt.repeat;
      auto model_units = [&](const SongInput& song, const std::vector<double>& b, const GenerateOptions& o) {
        return b.size() < 2 ? TagSequence{} : tags_of(generate_units(model, vocab, song.music, b, allowed, unit_beats, o));
      };
      auto bigram_units = [&](const std::vector<double>& b, const GenerateOptions& o) {
        return tags_of(decode_units(bigram.scorer(), vocab, static_cast<int>(b.size()), allowed, unit_beats, o));
      };
      rows[own_g].runs[0][static_cast<size_t>(i)] = model_units(d.song, beats, g);
      rows[bi_g].runs[0][static_cast<size_t>(i)] = bigram_units(beats, g);
      if (other) rows[swap_g].runs[0][static_cast<size_t>(i)] = model_units(other->song, other_beats, g);
      for (int s = 0; s < K; ++s) {
        GenerateOptions gs = g;
        gs.temperature = opt.temperature;
        gs.top_k = opt.top_k;
        gs.seed = static_cast<std::uint64_t>(s + 1);
        rows[own_s].runs[static_cast<size_t>(s)][static_cast<size_t>(i)] = model_units(d.song, beats, gs);
        rows[bi_s].runs[static_cast<size_t>(s)][static_cast<size_t>(i)] = bigram_units(beats, gs);
        if (other) rows[swap_s].runs[static_cast<size_t>(s)][static_cast<size_t>(i)] = model_units(other->song, other_beats, gs);
        GenerateOptions gc = gs;
        gc.temperature = 1.0;
        gc.top_k = V;
        rows[bc_s].runs[static_cast<size_t>(s)][static_cast<size_t>(i)] = bigram_units(beats, gc);
      }
      for (size_t k = 0; k < baselines.size(); ++k) {
        nn::CAUPredictor& bm = *baseline_models[k];
        auto units = [&](const GenerateOptions& o) {
          return tags_of(generate_units(bm, vocab, d.song.music, beats, allowed, unit_beats, o));
        };
        rows[baselines[k].greedy].runs[0][static_cast<size_t>(i)] = units(g);
        for (int s = 0; s < K; ++s) {
          GenerateOptions gs = g;
          gs.temperature = opt.temperature;
          gs.top_k = opt.top_k;
          gs.seed = static_cast<std::uint64_t>(s + 1);
          rows[baselines[k].sampled].runs[static_cast<size_t>(s)][static_cast<size_t>(i)] = units(gs);
        }
      }
      h.style_auto = infer_style(model, vocab, d.song.music, beats, allowed);
      GenerateOptions ga = g;
      ga.style = "auto";
      const auto first = decode_units(predictor_scores(model, d.song.music, beats), vocab, static_cast<int>(beats.size()),
                                      allowed, unit_beats, ga);
      h.style_first_unit = first.empty() ? "" : first[0].tag.substr(0, 1);
    }
  }
  int right = 0, right_first = 0;
  for (const HeldOutDance& h : rep.dances) right += h.style_auto == h.type, right_first += h.style_first_unit == h.type;
  rep.style_accuracy = n ? double(right) / n : 0;
  rep.style_accuracy_first_unit = n ? double(right_first) / n : 0;
  for (RowCandidates& r : rows) {
    for (const auto& run : r.runs) {
      r.row.single_ref.push_back(corpus_bleu(run, single_ref).bleu);
      r.row.multi_ref.push_back(corpus_bleu(run, multi_ref).bleu);
    }
    rep.rows.push_back(r.row);
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

namespace {
std::string fmt(double x, int digits = 3) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << x;
  return o.str();
}
std::string cell(const BleuRow& r, const std::vector<double>& v) {
  return v.size() > 1 ? fmt(r.mean(v)) + " ± " + fmt(r.spread(v)) : fmt(r.mean(v));
}
}  // namespace

std::string stage1_report_markdown(const Stage1EvalReport& r, const std::string& command) {
  std::ostringstream o;
  const Stage1EvalOptions& p = r.options;
  o << "Command: `" << command << "`\n\n"
    << r.dances.size() << " dances with music, " << p.folds << " folds by whole dance (stratified by type); "
    << "per fold " << p.train.epochs << " epochs of batch " << p.train.batch << ", seed " << p.train.seed
    << " + fold; sampled rows: " << p.samples << " seeds, top-" << p.top_k << ", temperature " << fmt(p.temperature, 2)
    << " (mean ± spread over the seeds); " << fmt(r.seconds / 60, 1) << " min.\n\n"
    << "| method | music | decoding | BLEU-4, single reference | BLEU-4, multi reference |\n"
    << "|---|---|---|---|---|\n";
  for (const BleuRow& row : r.rows)
    o << "| " << row.method << " | " << row.music << " | " << row.decoding << " | " << cell(row, row.single_ref) << " | "
      << cell(row, row.multi_ref) << " |\n";
  double tn = 0, vn = 0;
  for (double x : r.fold_train_nll) tn += x / static_cast<double>(r.fold_train_nll.size());
  for (double x : r.fold_val_nll) vn += x / static_cast<double>(r.fold_val_nll.size());
  int unseen = 0;
  for (const HeldOutDance& h : r.dances) unseen += h.swap_song_unseen;
  o << "\nTeacher-forced NLL, mean over folds: train " << fmt(tn) << ", held out " << fmt(vn) << ". Style chosen by "
    << "`--style auto` (from the music) matches the dance's type for " << fmt(100 * r.style_accuracy, 1)
    << " % of the held-out dances (the first unit's type: " << fmt(100 * r.style_accuracy_first_unit, 1) << " %). "
    << "The other-song control used a song also held out in the same fold for " << unseen << " of " << r.dances.size()
    << " dances (otherwise a training song of the type).\n\n"
    << "The paper's Table 1 (BLEU-4, protocol not stated): ChoreoNet 0.704, non-recurrent 0.539, one-to-one 0.0823. "
    << "Its figures are closest to the multi-reference column here: a generated sequence is rewarded for any "
    << "expert routine of its type, not only for the held-out dance's own.\n";
  return o.str();
}

std::string stage1_report_json(const Stage1EvalReport& r) {
  nlohmann::json j;
  const Stage1EvalOptions& p = r.options;
  j["options"] = {{"folds", p.folds}, {"samples", p.samples}, {"temperature", p.temperature}, {"top_k", p.top_k},
                  {"epochs", p.train.epochs}, {"batch", p.train.batch}, {"lr", p.train.lr}, {"seed", p.train.seed},
                  {"length", p.length}, {"repeat", p.repeat}, {"snap_to_beats", p.snap_to_beats}, {"patience", p.train.patience},
                  {"weight_decay", p.train.weight_decay}, {"transpose", p.train.transpose}, {"stretch", p.train.stretch},
                  {"jitter_s", p.train.jitter_s}, {"model", nlohmann::json::parse(p.model.to_json())}};
  for (const BleuRow& row : r.rows)
    j["rows"].push_back({{"method", row.method}, {"music", row.music}, {"decoding", row.decoding},
                         {"bleu_single", row.single_ref}, {"bleu_multi", row.multi_ref},
                         {"bleu_single_mean", row.mean(row.single_ref)}, {"bleu_multi_mean", row.mean(row.multi_ref)}});
  for (const HeldOutDance& h : r.dances)
    j["dances"].push_back({{"name", h.name}, {"type", h.type}, {"fold", h.fold}, {"span_beats", h.span_beats},
                           {"reference_units", h.reference_units}, {"val_nll", h.val_nll}, {"style_auto", h.style_auto}, {"style_first_unit", h.style_first_unit},
                           {"swap_song", h.swap_song}, {"swap_song_unseen", h.swap_song_unseen}});
  j["fold_train_nll"] = r.fold_train_nll;
  j["fold_val_nll"] = r.fold_val_nll;
  j["style_accuracy"] = r.style_accuracy;
  j["style_accuracy_first_unit"] = r.style_accuracy_first_unit;
  j["seconds"] = r.seconds;
  return j.dump(1) + "\n";
}

}  // namespace choreo::method
