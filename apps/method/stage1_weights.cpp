// See stage1_weights.h.
#include "apps/method/stage1_weights.h"

#include <sstream>
#include <stdexcept>

#include "core/rng.h"
#include "apps/method/weights_check.h"
#include "core/io.h"
#include "core/safetensors.h"

namespace choreo::method {
namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(item);
  return out;
}

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& t : items) s += (s.empty() ? "" : ",") + t;
  return s;
}

}  // namespace

void save_stage1_model(const std::string& path, const nn::CAUPredictor& model, const Vocabulary& vocab,
                       const std::map<std::string, int>& unit_beats, std::map<std::string, std::string> extra) {
  std::vector<std::string> beats;
  for (const std::string& t : vocab.tags) {
    auto it = unit_beats.find(t);
    beats.push_back(std::to_string(it == unit_beats.end() ? 0 : it->second));
  }
  extra["model"] = "CAUPredictor";
  extra["options"] = model.options.to_json();
  extra["vocabulary"] = join(vocab.tags);
  extra["unit_beats"] = join(beats);
  extra[kParamsChecksumKey] = params_checksum(model);
  model.save(path, extra);
}

Stage1Model load_stage1_model(const std::string& path) {
  require_regular_file(path);  // a folder reads as a huge size, a FIFO blocks
  return stage1_model_from(load_safetensors(path));
}

Stage1Model stage1_model_from(const SafetensorsFile& f) {
  const std::string& path = f.path;
  for (const char* key : {"options", "vocabulary", "unit_beats"})
    if (!f.metadata.count(key))
      throw std::runtime_error(path + ": no '" + key + "' metadata (not a CAU predictor from choreo train-cau)");
  Stage1Model p;
  p.metadata = f.metadata;
  const std::vector<std::string> tags = split(f.metadata.at("vocabulary"), ',');
  const size_t n = tags.size();
  if (n < 4 || tags[n - 3] != "SOD" || tags[n - 2] != "EOD" || tags[n - 1] != "NIL")
    throw std::runtime_error(path + ": the vocabulary metadata does not end with SOD, EOD, NIL");
  p.vocab = Vocabulary::from_tags(std::vector<std::string>(tags.begin(), tags.end() - 3));
  if (static_cast<size_t>(p.vocab.size()) != n)
    throw std::runtime_error(path + ": the vocabulary metadata names a unit twice");
  for (const std::string& b : split(f.metadata.at("unit_beats"), ',')) {
    size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(b, &used);
    } catch (const std::exception&) {
    }
    if (used != b.size() || v < 0 || v > 1000)
      throw std::runtime_error(path + ": unit_beats metadata holds '" + b + "', not a beat count");
    p.unit_beats.push_back(v);
  }
  nn::CAUPredictorOptions o;
  try {
    o = nn::CAUPredictorOptions::from_json(f.metadata.at("options"));
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": bad 'options' metadata: " + e.what());
  }
  if (o.vocab != p.vocab.size() || static_cast<int>(p.unit_beats.size()) != o.vocab)
    throw std::runtime_error(path + ": vocabulary metadata does not match the model");
  check_parameter_count(path, o.parameter_count(), f);
  Generator gen(0);
  p.model = std::make_unique<nn::CAUPredictor>(o, gen);
  p.model->load_state_dict(f);
  check_loaded_params(path, *p.model, f.metadata);
  return p;
}

}  // namespace choreo::method
