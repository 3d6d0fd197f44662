// Corpus BLEU (Papineni et al., ACL 2002) over CAU sequences: the score ChoreoNet reports for
// stage 1 (its Table 1). For every candidate, n-gram counts (n = 1..4) are clipped by the largest
// count of that n-gram in any of its references; clipped matches and candidate n-grams are summed
// over the whole corpus before dividing, so p_n = Σ clipped / Σ total. BLEU = BP · exp(Σ_n ¼ ln p_n),
// with the brevity penalty BP = exp(1 − r/c) when the total candidate length c is below the
// effective reference length r (per candidate, the reference length closest to its own; ties go
// to the shorter), else 1. No smoothing: a corpus with no matching 4-gram scores 0.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "apps/method/choreography.h"

namespace choreo::method {

using TagSequence = std::vector<std::string>;

struct BleuScore {
  double bleu = 0;
  std::array<double, 4> precision{};  // p_1 .. p_4
  double brevity_penalty = 0;
  long candidate_length = 0, reference_length = 0;  // c and r
};

// candidates[i] against references[i] (one or more sequences). Throws on mismatched sizes or a
// candidate without references.
BleuScore corpus_bleu(const std::vector<TagSequence>& candidates, const std::vector<std::vector<TagSequence>>& references);

// The tokens BLEU compares: the vocabulary's CAUs. START, HOLD and every other tag outside the CAU
// list (NIL), and SOD/EOD, are dropped.
TagSequence cau_tokens(const TagSequence& tags, const Vocabulary& vocab);

}  // namespace choreo::method
