// `choreo model-info`: the two ChoreoNet networks layer by layer — each layer's dotted name, its
// configuration and parameter shapes — with parameter counts per part and in total. Builds the
// networks from options (or from a checkpoint's stored config, which it also validates).
#include <iomanip>
#include <iostream>
#include <sstream>

#include "apps/cli.h"
#include "core/io.h"
#include "nn/cau_predictor.h"
#include "nn/checkpoint.h"
#include "nn/inpaint_net.h"

namespace {

using namespace choreo;
using namespace choreo::nn;

std::string with_commas(index_t n) {
  std::string s = std::to_string(n);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3) s.insert(static_cast<size_t>(i), ",");
  return s;
}

// Every leaf layer, depth first. A ReLU is folded into the line of the layer it follows.
void print_layers(const Module& m, const std::string& path, bool relu_after, std::ostream& os) {
  if (m.named_children().empty()) {
    std::ostringstream shapes;
    index_t n = 0;
    for (const auto& [pn, p] : m.own_parameters()) {
      shapes << (n ? "  " : "") << pn << " " << p.shape().str();
      n += p.numel();
    }
    os << "  " << std::left << std::setw(26) << (path.empty() ? "(root)" : path) << std::setw(42)
       << (m.describe() + (relu_after ? " + ReLU" : "")) << std::right << std::setw(10) << (n ? with_commas(n) : "-")
       << "  " << shapes.str() << "\n";
    return;
  }
  const auto& kids = m.named_children();
  for (size_t i = 0; i < kids.size(); ++i) {
    if (kids[i].second->type() == "ReLU" && i > 0) continue;  // already shown with its predecessor
    const bool relu = i + 1 < kids.size() && kids[i + 1].second->type() == "ReLU";
    print_layers(*kids[i].second, path.empty() ? kids[i].first : path + "." + kids[i].first, relu, os);
  }
}

void print_model(const Module& m, const std::string& title, const std::string& config, std::ostream& os) {
  os << title << "\n  config " << config << "\n";
  os << "  " << std::left << std::setw(26) << "layer" << std::setw(42) << "module" << std::right << std::setw(10)
     << "params" << "  shapes\n";
  print_layers(m, "", false, os);
  os << "  parameters by part:";
  for (const auto& [cn, c] : m.named_children()) os << "  " << cn << " " << with_commas(c->num_parameters());
  os << "\n  total parameters: " << with_commas(m.num_parameters()) << " (" << std::fixed << std::setprecision(2)
     << static_cast<double>(m.num_parameters()) * 4 / (1 << 20) << " MiB as f32)\n\n";
  os.unsetf(std::ios::fixed);
}

int run_model_info(const std::vector<std::string>& argv) {
  cli::Args args("model-info", "Print the ChoreoNet networks' layers and parameter counts.");
  args.option("--net", "NAME", "cau, inpaint or all", "all")
      .option("--part", "PART", "inpainting sub-model: joint (P=96), root (P=7) or both", "both")
      .option("--unet-plan", "PLAN", "U-Net channel plan: flat32 or 32-64-128-256", "flat32")
      .option("--vocab", "V", "CAU vocabulary size including SOD, EOD, NIL", "167")
      .option("--checkpoint", "FILE", "describe the network stored in this checkpoint instead (validated)");
  if (!args.parse(argv)) return 0;
  Generator gen(0);  // initial values are irrelevant here; only shapes are printed

  if (args.has("--checkpoint")) {
    const std::string path = args.get("--checkpoint");
    require_regular_file(path);  // a folder reads as a huge size, a FIFO blocks
    CheckpointInfo info = read_checkpoint_info(path);
    std::unique_ptr<Module> m;
    try {
      if (info.model_type == "CAUPredictor") m = std::make_unique<CAUPredictor>(CAUPredictorOptions::from_json(info.config_json), gen);
      else if (info.model_type == "InpaintNet") m = std::make_unique<InpaintNet>(InpaintNetOptions::from_json(info.config_json), gen);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(path + ": bad model config: " + e.what());
    }
    if (!m) throw std::runtime_error(path + ": unknown model type '" + info.model_type + "'");
    load_checkpoint(path, *m);  // validates names and shapes against the config
    print_model(*m, info.model_type + " from " + path + " (step " + std::to_string(info.step) + ", seed " +
                        std::to_string(info.seed) + ")",
                info.config_json, std::cout);
    return 0;
  }

  auto bad = [&](const std::string& msg) { return cli::UsageError(msg + "\n\n" + args.usage()); };
  const std::string net = args.get("--net"), part = args.get("--part"), plan = args.get("--unet-plan");
  if (net != "cau" && net != "inpaint" && net != "all") throw bad("--net: '" + net + "' is not cau, inpaint or all");
  if (part != "joint" && part != "root" && part != "both") throw bad("--part: '" + part + "' is not joint, root or both");
  if (plan != "flat32" && plan != "32-64-128-256") throw bad("--unet-plan: '" + plan + "' is not flat32 or 32-64-128-256");
  const int vocab = args.get_int("--vocab", 4, 1000000);

  if (net != "inpaint") {
    CAUPredictorOptions o;
    o.vocab = vocab;
    CAUPredictor m(o, gen);
    print_model(m, "CAUPredictor — vocabulary " + std::to_string(vocab) + " (" + std::to_string(vocab - 3) +
                       " CAUs + SOD, EOD, NIL), window [14, 1000]",
                o.to_json(), std::cout);
  }
  if (net != "cau") {
    for (std::string p : {"joint", "root"}) {
      if (part != "both" && part != p) continue;
      InpaintNetOptions o = InpaintNetOptions::preset(p, plan);
      InpaintNet m(o, gen);
      print_model(m, "InpaintNet — " + p + " sub-model, P = " + std::to_string(o.params) + ", U-Net plan " + plan +
                         ", input [N, 192, " + std::to_string(o.params) + "]",
                  o.to_json(), std::cout);
    }
  }
  return 0;
}

}  // namespace

CHOREO_COMMAND("model-info", "print the networks' layers and parameter counts", run_model_info);
