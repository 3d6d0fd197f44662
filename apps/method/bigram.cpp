// See bigram.h.
#include "apps/method/bigram.h"

#include <cmath>
#include <stdexcept>

namespace choreo::method {

BigramModel::BigramModel(const Vocabulary& vocab, const std::vector<const ExpertDance*>& dances, double alpha)
    : V_(vocab.size()), counts_(static_cast<size_t>(V_ * V_), 0), logp_(static_cast<size_t>(V_ * V_)) {
  if (!(alpha > 0)) throw std::invalid_argument("BigramModel: alpha must be positive");
  for (const ExpertDance* d : dances) {
    int prev = vocab.sod();
    for (const std::string& tag : d->movements) {
      const int next = vocab.id_of(tag);
      counts_[static_cast<size_t>(prev * V_ + next)]++;
      prev = next;
    }
    counts_[static_cast<size_t>(prev * V_ + vocab.eod())]++;
  }
  for (int p = 0; p < V_; ++p) {
    double row = 0;
    for (int n = 0; n < V_; ++n) row += static_cast<double>(counts_[static_cast<size_t>(p * V_ + n)]) + alpha;
    for (int n = 0; n < V_; ++n)
      logp_[static_cast<size_t>(p * V_ + n)] = std::log((static_cast<double>(counts_[static_cast<size_t>(p * V_ + n)]) + alpha) / row);
  }
}

NextUnitScores BigramModel::scorer() const {
  return [this](int, int prev, std::vector<double>& logp) {
    for (int n = 0; n < V_; ++n) logp[static_cast<size_t>(n)] = log_prob(prev, n);
  };
}

}  // namespace choreo::method
