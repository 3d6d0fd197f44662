// See bleu.h.
#include "apps/method/bleu.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <stdexcept>

namespace choreo::method {
namespace {

constexpr int kMaxN = 4;

std::map<TagSequence, int> ngram_counts(const TagSequence& s, int n) {
  std::map<TagSequence, int> counts;
  for (size_t i = 0; i + static_cast<size_t>(n) <= s.size(); ++i)
    counts[TagSequence(s.begin() + static_cast<long>(i), s.begin() + static_cast<long>(i) + n)]++;
  return counts;
}

}  // namespace

BleuScore corpus_bleu(const std::vector<TagSequence>& candidates, const std::vector<std::vector<TagSequence>>& references) {
  if (candidates.size() != references.size())
    throw std::invalid_argument("corpus_bleu: " + std::to_string(candidates.size()) + " candidates but " +
                                std::to_string(references.size()) + " reference sets");
  std::array<long, kMaxN> matched{}, total{};
  BleuScore s;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const TagSequence& cand = candidates[i];
    const std::vector<TagSequence>& refs = references[i];
    if (refs.empty()) throw std::invalid_argument("corpus_bleu: candidate " + std::to_string(i) + " has no reference");
    for (int n = 1; n <= kMaxN; ++n) {
      std::map<TagSequence, int> max_ref;
      for (const TagSequence& r : refs)
        for (const auto& [g, c] : ngram_counts(r, n)) max_ref[g] = std::max(max_ref[g], c);
      for (const auto& [g, c] : ngram_counts(cand, n)) {
        auto it = max_ref.find(g);
        matched[static_cast<size_t>(n - 1)] += std::min(c, it == max_ref.end() ? 0 : it->second);
        total[static_cast<size_t>(n - 1)] += c;
      }
    }
    const long c = static_cast<long>(cand.size());
    long best = static_cast<long>(refs[0].size());
    for (const TagSequence& r : refs) {
      const long len = static_cast<long>(r.size());
      if (std::labs(len - c) < std::labs(best - c) || (std::labs(len - c) == std::labs(best - c) && len < best)) best = len;
    }
    s.candidate_length += c;
    s.reference_length += best;
  }
  double log_sum = 0;
  bool zero = false;
  for (int n = 0; n < kMaxN; ++n) {
    s.precision[static_cast<size_t>(n)] = total[static_cast<size_t>(n)] ? double(matched[static_cast<size_t>(n)]) / double(total[static_cast<size_t>(n)]) : 0;
    if (s.precision[static_cast<size_t>(n)] == 0) zero = true;
    else log_sum += std::log(s.precision[static_cast<size_t>(n)]) / kMaxN;
  }
  const double c = static_cast<double>(s.candidate_length), r = static_cast<double>(s.reference_length);
  s.brevity_penalty = c == 0 ? 0 : (c < r ? std::exp(1 - r / c) : 1.0);
  s.bleu = zero ? 0 : s.brevity_penalty * std::exp(log_sum);
  return s;
}

TagSequence cau_tokens(const TagSequence& tags, const Vocabulary& vocab) {
  TagSequence out;
  for (const std::string& t : tags)
    if (vocab.is_cau(vocab.id_of(t))) out.push_back(t);
  return out;
}

}  // namespace choreo::method
