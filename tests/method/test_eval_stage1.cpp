// The stage-1 protocol end to end on a tiny synthetic corpus: every dance is held out exactly once,
// every row has its runs, scores are BLEU values, and the whole report is deterministic.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "apps/method/eval_stage1.h"

using namespace choreo;
using namespace choreo::method;

namespace {
Stage1Corpus synthetic_corpus() {
  Stage1Corpus c;
  std::vector<std::string> tags;
  for (const char* type : {"C", "R"})
    for (int i = 1; i <= 6; ++i) tags.push_back(std::string(type) + "-" + std::to_string(i) + "-1");
  c.vocab = Vocabulary::from_tags(tags);
  for (const std::string& t : tags) c.unit_beats[t] = 2 + (t[2] - '0') % 2;
  Generator gen(5);
  for (int k = 0; k < 6; ++k) {
    DanceWithMusic d;
    d.dance.type = k % 2 ? "R" : "C";
    d.dance.id = k + 1;
    d.dance.name = "DANCE_" + d.dance.type + "_" + std::to_string(k + 1);
    for (int u = 0; u < 10; ++u) {
      d.dance.movements.push_back(d.dance.type + "-" + std::to_string(1 + (u + k) % 6) + "-1");
      d.dance.beats.push_back(c.unit_beats[d.dance.movements.back()]);
    }
    d.dance.start_frame = 25;
    d.dance.end_frame = 25 + d.dance.total_beats() * 25 / 2;  // 0.5 s beats
    d.song.music.frames = 100 * 40;
    d.song.music.x.resize(static_cast<size_t>(d.song.music.frames * 14));
    for (float& v : d.song.music.x) v = static_cast<float>(gen.uniform());
    for (int b = 0; b < 78; ++b) d.song.beats.push_back(0.5 * b);
    c.dances.push_back(d.dance);
    c.with_music.push_back(d);
  }
  return c;
}
}  // namespace

TEST_CASE("eval-cau's protocol holds out every dance once and scores every row", "[method][eval]") {
  const Stage1Corpus corpus = synthetic_corpus();
  Stage1EvalOptions o;
  o.folds = 3;
  o.samples = 2;
  o.train.epochs = 2;
  o.model.window = 64;
  o.model.enc_channels = {4, 4};
  o.model.m_dim = o.model.emb_dim = o.model.hidden = 8;
  o.baselines = true;
  const Stage1EvalReport r = evaluate_stage1_protocol(corpus, o);
  REQUIRE(r.dances.size() == 6);
  std::vector<int> per_fold(3);
  for (const HeldOutDance& h : r.dances) {
    REQUIRE(h.fold >= 0);
    REQUIRE(h.fold < 3);
    per_fold[static_cast<size_t>(h.fold)]++;
    CHECK(h.span_beats > 10);
    CHECK(h.reference_units == 10);
    CHECK(!h.swap_song.empty());
    CHECK(h.swap_song != h.name);
  }
  CHECK(per_fold == std::vector<int>{2, 2, 2});
  REQUIRE(r.rows.size() == 11);  // 7 rows + 2 per baseline
  for (const BleuRow& row : r.rows) {
    INFO(row.method << " / " << row.music << " / " << row.decoding);
    CHECK(row.single_ref.size() == (row.decoding == "greedy" ? 1u : 2u));
    for (size_t k = 0; k < row.single_ref.size(); ++k) {
      CHECK(row.single_ref[k] >= 0);
      CHECK(row.single_ref[k] <= 1);
      CHECK(row.multi_ref[k] >= 0);
      CHECK(row.multi_ref[k] <= 1);
    }
  }
  CHECK(r.fold_val_nll.size() == 3);
  const Stage1EvalReport again = evaluate_stage1_protocol(corpus, o);
  for (size_t i = 0; i < r.rows.size(); ++i) CHECK(again.rows[i].single_ref == r.rows[i].single_ref);
  CHECK(!stage1_report_markdown(r, "choreo eval-cau").empty());
  CHECK(nlohmann::json::parse(stage1_report_json(r))["rows"].size() == 11);
}
