// Stage-1 data: the expert choreographies (CAU sequences with beat counts) and the CAU vocabulary.
//
// Vocabulary: the CAUs named in movement_interval.csv (164 in the dataset), then SOD (start of
// dance), EOD (end of dance) and NIL — the units with no motion clip (`START`, `HOLD`, the intro and
// outro poses `X-0-N`), which the dataset's sequences contain but stage 2 cannot dance.
#pragma once
#include <map>
#include <string>
#include <vector>

namespace choreo::method {

struct Vocabulary {
  std::vector<std::string> tags;   // id -> tag; the last three are SOD, EOD, NIL
  std::map<std::string, int> ids;  // tag -> id
  int sod() const { return static_cast<int>(tags.size()) - 3; }
  int eod() const { return static_cast<int>(tags.size()) - 2; }
  int nil() const { return static_cast<int>(tags.size()) - 1; }
  int size() const { return static_cast<int>(tags.size()); }
  int id_of(const std::string& tag) const;  // NIL for a tag outside the CAU list
  bool is_cau(int id) const { return id >= 0 && id < sod(); }

  static Vocabulary from_tags(const std::vector<std::string>& cau_tags);  // appends SOD, EOD, NIL
};

struct ExpertDance {
  std::string name;          // "DANCE_C_1"
  std::string type;          // C, R, T or W
  int id = 0;                // dance_id: music/<type>/<id>.mp3
  int start_frame = 0;       // music frames at 25 fps where the first unit starts
  int end_frame = 0;         // ... and where the last unit ends
  std::vector<std::string> movements;
  std::vector<int> beats;    // beats of each unit
  int total_beats() const;
  double beat_period_s() const;  // of the (uniform) annotated grid
};

// Reads choreography/{C,R,T,W}.json under `data_dir` (the choreonet folder). Every field is checked
// against plausibility bounds taken from the dataset (choreography.cpp); throws
// "<file>: <dance name>/<field> ..." on the first that fails, and when no file holds a dance.
std::vector<ExpertDance> load_expert_dances(const std::string& choreonet_dir);
// CAU tags in movement_interval.csv order (duplicates kept; Vocabulary drops them), and each CAU's
// beat count (the first row with one). Read by motion::read_movement_intervals, the clip library's
// reader, so both accept and refuse the same files.
std::vector<std::string> load_cau_tags(const std::string& choreonet_dir, std::map<std::string, int>* beats = nullptr);
// The two readers' parsers: the text of one choreography/<type>.json and of movement_interval.csv;
// `path` names the text in the errors.
std::vector<ExpertDance> parse_expert_dances(const std::string& text, const std::string& path);
std::vector<std::string> parse_cau_tags(const std::string& text, const std::string& path, std::map<std::string, int>* beats = nullptr);

}  // namespace choreo::method
