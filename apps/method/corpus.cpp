// See corpus.h.
#include "apps/method/corpus.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <numeric>
#include <stdexcept>

namespace fs = std::filesystem;

namespace choreo::method {

Stage1Corpus load_stage1_corpus(const std::string& choreonet_dir, const std::string& cache_dir,
                                const FrontEnd& front_end) {
  if (!fs::is_directory(choreonet_dir)) throw std::runtime_error(choreonet_dir + ": no such data folder");
  Stage1Corpus c;
  c.vocab = Vocabulary::from_tags(load_cau_tags(choreonet_dir, &c.unit_beats));
  c.dances = load_expert_dances(choreonet_dir);
  for (const ExpertDance& d : c.dances) {
    const std::string path = choreonet_dir + "/music/" + d.type + "/" + std::to_string(d.id) + ".mp3";
    if (!fs::exists(path)) continue;
    std::cerr << "corpus: analysing " << path << "\n";
    try {
      c.with_music.push_back({d, analyse_song(path, cache_dir, "", front_end)});
    } catch (const std::exception& e) {
      // The dataset has damaged files (e.g. a truncated MP3): leave that dance out, say so.
      std::cerr << "corpus: warning: skipping " << d.name << ": " << e.what() << "\n";
    }
  }
  if (c.with_music.empty()) throw std::runtime_error(choreonet_dir + "/music: no song of any dance found");
  return c;
}

std::vector<bool> hold_out_last_of_each_type(const std::vector<const ExpertDance*>& dances) {
  std::map<std::string, int> last_id;
  for (const ExpertDance* d : dances) {
    auto [it, fresh] = last_id.emplace(d->type, d->id);
    if (!fresh) it->second = std::max(it->second, d->id);
  }
  std::vector<bool> held(dances.size());
  for (size_t i = 0; i < dances.size(); ++i) held[i] = dances[i]->id == last_id[dances[i]->type];
  return held;
}

std::vector<int> stratified_folds(const std::vector<const ExpertDance*>& dances, int k) {
  const int n = static_cast<int>(dances.size());
  if (k < 2 || k > n)
    throw std::invalid_argument("stratified_folds: need 2 <= k <= " + std::to_string(n) + " dances, got k = " +
                                std::to_string(k));
  std::vector<int> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const ExpertDance &x = *dances[static_cast<size_t>(a)], &y = *dances[static_cast<size_t>(b)];
    return x.type != y.type ? x.type < y.type : x.id < y.id;
  });
  std::vector<int> fold(static_cast<size_t>(n));
  int next = 0;  // dealing continues across types, so fold sizes differ by at most one
  for (int i : order) fold[static_cast<size_t>(i)] = next++ % k;
  return fold;
}

}  // namespace choreo::method
