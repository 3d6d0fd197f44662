// The music-blind baseline of stage 1: a CAU bigram. P(next | previous) comes from counts over the
// training dances' unit chains (SOD → u_1 → … → u_n → EOD; START, HOLD and other units without a
// clip count as NIL), smoothed by adding `alpha` to every count. Decoded by the same rule as the
// networks (decode_units), it says how far grammar alone gets: a model that listens must beat it.
#pragma once
#include <vector>

#include "apps/method/choreography.h"
#include "apps/method/stage1.h"

namespace choreo::method {

class BigramModel {
 public:
  BigramModel(const Vocabulary& vocab, const std::vector<const ExpertDance*>& dances, double alpha = 0.01);
  double log_prob(int prev, int next) const { return logp_[static_cast<size_t>(prev * V_ + next)]; }
  long count(int prev, int next) const { return counts_[static_cast<size_t>(prev * V_ + next)]; }
  // The scorer for decode_units: the beat (the music) is ignored.
  NextUnitScores scorer() const;

 private:
  int V_;
  std::vector<long> counts_;   // [V][V]
  std::vector<double> logp_;   // [V][V] log P(next | prev)
};

}  // namespace choreo::method
