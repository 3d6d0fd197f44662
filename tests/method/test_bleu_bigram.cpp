// The stage-1 evaluation's scorer and its music-blind baseline, on cases computed by hand.
#include <catch2/catch.hpp>

#include <cmath>

#include "apps/method/bigram.h"
#include "apps/method/bleu.h"

using namespace choreo::method;

TEST_CASE("corpus BLEU-4: precisions, clipping, brevity, multiple references", "[method][bleu]") {
  // One differing last unit: p = 4/5, 3/4, 2/3, 1/2; equal lengths.
  BleuScore s = corpus_bleu({{"A", "B", "C", "D", "X"}}, {{{"A", "B", "C", "D", "Y"}}});
  CHECK(s.precision[0] == Approx(0.8));
  CHECK(s.precision[3] == Approx(0.5));
  CHECK(s.brevity_penalty == 1.0);
  CHECK(s.bleu == Approx(std::pow(0.8 * 0.75 * (2.0 / 3) * 0.5, 0.25)));

  // A perfect but short candidate: BP = exp(1 − 8/4).
  s = corpus_bleu({{"A", "B", "C", "D"}}, {{{"A", "B", "C", "D", "E", "F", "G", "H"}}});
  CHECK(s.brevity_penalty == Approx(std::exp(-1.0)));
  CHECK(s.bleu == Approx(std::exp(-1.0)));
  CHECK(s.reference_length == 8);

  // The closest reference length counts (3 is closer to 4 than 8 is), ties go to the shorter.
  s = corpus_bleu({{"A", "B", "C", "D"}}, {{{"A", "B", "C", "D", "E", "F", "G", "H"}, {"A", "B", "C"}}});
  CHECK(s.reference_length == 3);
  CHECK(s.brevity_penalty == 1.0);
  s = corpus_bleu({{"A", "B", "C", "D"}}, {{{"A", "B", "C", "D", "E"}, {"A", "B", "C"}}});
  CHECK(s.reference_length == 3);

  // Clipping: "A" appears at most twice in the reference; with two references, the larger count.
  s = corpus_bleu({{"A", "A", "A", "A"}}, {{{"A", "B", "A", "C"}}});
  CHECK(s.precision[0] == Approx(0.5));
  CHECK(s.bleu == 0);  // no matching 4-gram, no smoothing
  s = corpus_bleu({{"A", "A", "A", "A"}}, {{{"A", "B", "A", "C"}, {"A", "A", "A", "B"}}});
  CHECK(s.precision[0] == Approx(0.75));
  CHECK(s.precision[2] == Approx(0.5));

  // Corpus level: counts are pooled before dividing (not a mean of sentence scores).
  s = corpus_bleu({{"A", "B", "C", "D", "X"}, {"A", "B", "C", "D"}}, {{{"A", "B", "C", "D", "Y"}}, {{"A", "B", "C", "D"}}});
  CHECK(s.precision[0] == Approx(8.0 / 9));
  CHECK(s.precision[1] == Approx(6.0 / 7));
  CHECK(s.precision[2] == Approx(4.0 / 5));
  CHECK(s.precision[3] == Approx(2.0 / 3));
  CHECK(s.bleu == Approx(std::pow(8.0 / 9 * 6.0 / 7 * 4.0 / 5 * 2.0 / 3, 0.25)));

  CHECK(corpus_bleu({{"A", "B", "C", "D", "E"}}, {{{"A", "B", "C", "D", "E"}}}).bleu == Approx(1.0));
  CHECK_THROWS(corpus_bleu({{"A"}}, {}));
  CHECK_THROWS(corpus_bleu({{"A"}}, {{}}));
}

TEST_CASE("cau_tokens keeps the CAUs and drops START, HOLD, unknown tags and SOD/EOD", "[method][bleu]") {
  const Vocabulary v = Vocabulary::from_tags({"C-1-1", "C-2-1"});
  CHECK(cau_tokens({"START", "C-1-1", "HOLD", "C-9-9", "C-2-1", "SOD", "EOD", "NIL"}, v) == TagSequence{"C-1-1", "C-2-1"});
}

TEST_CASE("the bigram baseline: smoothed counts over unit chains, decoded by the shared rule", "[method][bigram]") {
  const Vocabulary v = Vocabulary::from_tags({"C-1-1", "C-2-1", "C-3-1", "C-4-1", "C-5-1", "C-6-1"});
  const int A = v.id_of("C-1-1"), B = v.id_of("C-2-1");
  ExpertDance d1, d2;
  d1.type = d2.type = "C";
  d1.movements = {"C-1-1", "C-2-1", "C-1-1"};
  d2.movements = {"C-1-1", "START", "C-2-1"};
  const double alpha = 0.5;
  BigramModel bg(v, {&d1, &d2}, alpha);
  CHECK(bg.count(v.sod(), A) == 2);
  CHECK(bg.count(A, B) == 1);
  CHECK(bg.count(A, v.nil()) == 1);  // START has no clip
  CHECK(bg.count(v.nil(), B) == 1);
  CHECK(bg.count(A, v.eod()) == 1);
  CHECK(bg.count(B, v.eod()) == 1);
  const double V = v.size();
  CHECK(bg.log_prob(A, B) == Approx(std::log((1 + alpha) / (3 + V * alpha))));
  CHECK(bg.log_prob(v.sod(), A) == Approx(std::log((2 + alpha) / (2 + V * alpha))));
  double total = 0;
  for (int n = 0; n < v.size(); ++n) total += std::exp(bg.log_prob(B, n));
  CHECK(total == Approx(1.0));

  // Greedy decoding: SOD → A; after A the best CAU is B (EOD and NIL are never chosen); after B, A.
  std::vector<int> unit_beats(static_cast<size_t>(v.size()), 0);
  for (int t = 0; t < v.sod(); ++t) unit_beats[static_cast<size_t>(t)] = 2;
  std::vector<bool> allowed(static_cast<size_t>(v.size()), true);
  GenerateOptions o;
  o.style = "C";
  o.temperature = 0;
  const auto units = decode_units(bg.scorer(), v, 11, allowed, unit_beats, o);  // 10 beats: 5 units
  REQUIRE(units.size() == 5);
  for (size_t i = 0; i < units.size(); ++i) CHECK(units[i].token == (i % 2 == 0 ? A : B));
}
