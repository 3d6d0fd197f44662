// The stage-1 corpus: the expert dances, the CAU vocabulary and every dance's analysed music, and
// the policies that split it into training and held-out dances (always by whole dance, so no
// window of a held-out song is ever seen in training).
#pragma once
#include <map>
#include <string>
#include <vector>

#include "apps/method/choreography.h"
#include "apps/method/song_features.h"

namespace choreo::method {

struct DanceWithMusic {
  ExpertDance dance;
  SongInput song;
};

struct Stage1Corpus {
  Vocabulary vocab;
  std::map<std::string, int> unit_beats;   // CAU tag -> beats (movement_interval.csv)
  std::vector<ExpertDance> dances;         // every expert dance, with music or not
  std::vector<DanceWithMusic> with_music;  // the dances whose song exists and decodes, in file order
};

// Reads the choreographies and the CAU list under `choreonet_dir` and analyses every song that
// exists with `front_end` (features cached in `cache_dir` if not empty). A song that fails to decode
// is left out with a warning on stderr; no song at all is an error naming the folder.
Stage1Corpus load_stage1_corpus(const std::string& choreonet_dir, const std::string& cache_dir,
                                const FrontEnd& front_end = {});

// The validation split of `train-cau`: the last dance (by dance_id) of each type. [n] true = held out.
std::vector<bool> hold_out_last_of_each_type(const std::vector<const ExpertDance*>& dances);

// k folds by whole dance, stratified by type: within each type (in dance_id order) the dances are
// dealt to folds 0, 1, …, k−1 in turn, the deal for each type starting where the previous type's
// ended, so every fold holds about n/k dances and each type's dances spread over the folds.
// Returns [n] fold ids in [0, k). Deterministic; k ≥ 2 and ≤ n.
std::vector<int> stratified_folds(const std::vector<const ExpertDance*>& dances, int k);

}  // namespace choreo::method
