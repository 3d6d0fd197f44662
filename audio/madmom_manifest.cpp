// Reading madmom's networks from .npy files and manifest.json (see madmom_manifest.h).
#include "audio/madmom_manifest.h"

#include <filesystem>
#include <stdexcept>

#include "core/io.h"
#include "core/npy.h"

namespace choreo::audio {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
[[noreturn]] void fail(const std::string& file, const std::string& problem) {
  throw std::runtime_error(file + ": " + problem);
}
}  // namespace

std::string madmom_manifest_dir(const std::string& dir) {
  std::error_code ec;
  if (fs::is_regular_file(fs::path(dir) / "manifest.json", ec)) return dir;
  if (fs::is_regular_file(fs::path(dir) / "npy" / "manifest.json", ec)) return (fs::path(dir) / "npy").string();
  if (!fs::exists(dir, ec)) fail(dir, "no such folder (madmom's models: a copy of madmom_models with npy/manifest.json)");
  fail(dir, "no manifest.json here or in npy/ (madmom's models converted to .npy with a manifest)");
}

MadmomManifest read_madmom_manifest(const std::string& dir_in) {
  MadmomManifest m;
  m.dir = madmom_manifest_dir(dir_in);
  m.path = (fs::path(m.dir) / "manifest.json").string();
  try {
    m.root = json::parse(read_file(m.path));
  } catch (const json::exception& e) {
    fail(m.path, std::string("not valid JSON: ") + e.what());
  }
  if (!m.root.is_object()) fail(m.path, "not a JSON object of networks");
  return m;
}

const json& madmom_network_layers(const MadmomManifest& m, const std::string& name, size_t min_layers) {
  if (!m.root.contains(name)) fail(m.path, "no network named '" + name + "'");
  const json& net = m.root[name];
  if (!net.is_object() || !net.contains("layers") || !net["layers"].is_array() || net["layers"].size() < min_layers)
    fail(m.path, name + ": no layers, or fewer than " + std::to_string(min_layers));
  return net["layers"];
}

Tensor load_madmom_array(const MadmomManifest& m, const json& entry, const std::string& what, const Shape& shape) {
  if (!entry.is_object() || !entry.contains("npy") || !entry["npy"].is_string())
    fail(m.path, what + ": no \"npy\" file named");
  const std::string path = (fs::path(m.dir) / entry["npy"].get<std::string>()).string();
  Tensor t = read_npy(path);
  if (t.shape() != shape) fail(path, "shape " + t.shape().str() + ", the network needs " + shape.str() + " for " + what);
  return t;
}

}  // namespace choreo::audio
