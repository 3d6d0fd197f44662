// Motion pack writer and loader: see motion_pack.h.
#include "motion/motion_pack.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/io.h"
#include "motion/quat.h"

#ifndef CHOREO_DEFAULT_PACK
#define CHOREO_DEFAULT_PACK "assets/pack"
#endif

namespace choreo::motion {
namespace fs = std::filesystem;
using nlohmann::json;
namespace {

constexpr int kBits = 15;
constexpr size_t kQuatBytes = 6;

json vecs(const std::vector<Eigen::Vector3d>& v) {
  json a = json::array();
  for (const auto& x : v) a.push_back({std::round(x.x() * 100) / 100, std::round(x.y() * 100) / 100, std::round(x.z() * 100) / 100});
  return a;
}
std::vector<Eigen::Vector3d> unvecs(const json& a) {
  std::vector<Eigen::Vector3d> v;
  for (const auto& x : a) v.emplace_back(x.at(0).get<double>(), x.at(1).get<double>(), x.at(2).get<double>());
  return v;
}
json rounded(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(std::round(x * 100) / 100);
  return a;
}
void put_f32(std::string& b, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((u >> (8 * i)) & 0xff));
}
float get_f32(const unsigned char* p) {
  const std::uint32_t u = p[0] | (p[1] << 8) | (p[2] << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
  float v;
  std::memcpy(&v, &u, 4);
  return v;
}

}  // namespace

double leg_length(const Skeleton& s) {
  const int knee = s.find("LeftShank"), ankle = s.find("LeftFoot");
  if (knee < 0 || ankle < 0) return 0;
  return s.offsets[static_cast<size_t>(knee)].norm() + s.offsets[static_cast<size_t>(ankle)].norm();
}

PackStats write_motion_pack(const CauLibrary& lib, const std::string& dir, const std::string& source_note) {
  if (lib.clips.empty()) throw std::runtime_error(dir + ": nothing to write (no clip has motion)");
  fs::create_directories(dir);
  // Default skeleton: the mean of the capture skeletons' offsets.
  Skeleton def = lib.skeletons.begin()->second;
  for (size_t j = 0; j < def.offsets.size(); ++j) {
    Eigen::Vector3d o = Eigen::Vector3d::Zero(), e = Eigen::Vector3d::Zero();
    for (const auto& [name, s] : lib.skeletons) { o += s.offsets[j]; e += s.end_sites[j]; }
    def.offsets[j] = o / static_cast<double>(lib.skeletons.size());
    def.end_sites[j] = e / static_cast<double>(lib.skeletons.size());
  }
  json idx;
  idx["format"] = "choreo-motion-pack";
  idx["version"] = 1;
  idx["fps"] = lib.clips.front().motion.fps;
  idx["quat_bits"] = kBits;
  idx["frame_layout"] = "root xyz float32 mm, then per joint a 48-bit little-endian smallest-three quaternion code";
  idx["source"] = source_note;
  idx["skeleton"] = {{"names", def.names}, {"parents", def.parents}, {"offsets_mm", vecs(def.offsets)}, {"end_sites_mm", vecs(def.end_sites)}};
  for (const auto& [name, s] : lib.skeletons) idx["captures"][name] = {{"offsets_mm", vecs(s.offsets)}, {"end_sites_mm", vecs(s.end_sites)}};
  std::map<std::string, std::string> files;
  PackStats st;
  json caus = json::array();
  for (const CauClip& c : lib.clips) {
    const std::string file = "clips_" + c.dance_type + ".bin";
    std::string& b = files[file];
    const size_t offset = b.size();
    const Motion& m = c.motion;
    for (int f = 0; f < m.frames(); ++f) {
      for (int a = 0; a < 3; ++a) put_f32(b, static_cast<float>(m.root_pos[static_cast<size_t>(f)][a]));
      for (int j = 0; j < m.joints(); ++j) {
        const std::uint64_t code = quantise_quat(m.q(f, j), kBits);
        for (size_t i = 0; i < kQuatBytes; ++i) b.push_back(static_cast<char>((code >> (8 * i)) & 0xff));
      }
    }
    caus.push_back({{"tag", c.tag}, {"dance_type", c.dance_type}, {"capture", c.capture}, {"source_start", c.source_start},
                    {"source_end", c.source_end}, {"beats", c.beats}, {"frames", m.frames()}, {"file", file}, {"offset", offset},
                    {"kinematic_beats", rounded(c.kinematic_beats)}, {"beat_anchors", rounded(c.beat_anchors)}});
    st.clips++;
    st.frames += static_cast<size_t>(m.frames());
  }
  idx["caus"] = caus;
  json nm = json::array();
  for (const auto& n : lib.no_motion) nm.push_back({{"tag", n.tag}, {"reason", n.reason}, {"beats", n.beats}});
  idx["no_motion"] = nm;
  for (const auto& [name, bytes] : files) {
    choreo::write_file_atomic(dir + "/" + name, bytes);
    st.files.emplace_back(name, bytes.size());
    st.bytes += bytes.size();
  }
  const std::string text = idx.dump(1);
  choreo::write_file_atomic(dir + "/index.json", text);
  st.files.emplace_back("index.json", text.size());
  st.bytes += text.size();
  return st;
}

std::string MotionPack::default_dir() {
  const char* env = std::getenv("CHOREO_PACK");
  return env && *env ? env : CHOREO_DEFAULT_PACK;
}

MotionPack MotionPack::load(const std::string& dir) {
  const std::string ip = dir + "/index.json";
  MotionPack p;
  p.dir_ = dir;
  json idx;
  try {
    idx = json::parse(choreo::read_file(ip));
  } catch (const json::exception& e) {
    throw std::runtime_error(ip + ": malformed pack index (" + e.what() + ")");
  }
  try {
    if (idx.at("format") != "choreo-motion-pack" || idx.at("version") != 1) throw std::runtime_error("not a version-1 choreo motion pack");
    p.fps_ = idx.at("fps").get<double>();
    p.bits_ = idx.at("quat_bits").get<int>();
    if (p.bits_ != kBits) throw std::runtime_error("unsupported quat_bits");
    auto read_skel = [&](const json& names, const json& parents, const json& off, const json& ends) {
      Skeleton s;
      s.names = names.get<std::vector<std::string>>();
      s.parents = parents.get<std::vector<int>>();
      s.offsets = unvecs(off);
      s.end_sites = unvecs(ends);
      s.check();
      return s;
    };
    const json& sk = idx.at("skeleton");
    p.skeleton_ = read_skel(sk.at("names"), sk.at("parents"), sk.at("offsets_mm"), sk.at("end_sites_mm"));
    for (const auto& [name, c] : idx.at("captures").items())
      p.capture_skeletons_[name] = read_skel(sk.at("names"), sk.at("parents"), c.at("offsets_mm"), c.at("end_sites_mm"));
    const size_t frame_bytes = 12 + kQuatBytes * p.skeleton_.names.size();
    for (const auto& c : idx.at("caus")) {
      CauInfo i;
      i.tag = c.at("tag");
      i.dance_type = c.at("dance_type");
      i.capture = c.at("capture");
      i.beats = c.at("beats");
      i.frames = c.at("frames");
      i.source_start = c.at("source_start");
      i.source_end = c.at("source_end");
      i.kinematic_beats = c.at("kinematic_beats").get<std::vector<double>>();
      i.beat_anchors = c.at("beat_anchors").get<std::vector<double>>();
      if (i.frames < 2 || i.beats < 1 || i.beat_anchors.size() != static_cast<size_t>(i.beats) + 1)
        throw std::runtime_error("CAU " + i.tag + " has inconsistent frames/beats/anchors");
      if (!p.capture_skeletons_.count(i.capture)) throw std::runtime_error("CAU " + i.tag + " names unknown capture " + i.capture);
      const std::string file = c.at("file");
      if (file.find('/') != std::string::npos || file.find("..") != std::string::npos) throw std::runtime_error("CAU " + i.tag + " names a file outside the pack");
      if (!p.file_bytes_.count(file)) p.file_bytes_[file] = choreo::read_file(dir + "/" + file);
      const size_t off = c.at("offset");
      const size_t need = static_cast<size_t>(i.frames) * frame_bytes;
      if (off > p.file_bytes_[file].size() || need > p.file_bytes_[file].size() - off)
        throw std::runtime_error("CAU " + i.tag + " runs past the end of " + file + " (truncated pack?)");
      p.where_[i.tag] = {file, off};
      p.info_[i.tag] = i;
    }
    for (const auto& n : idx.at("no_motion")) p.no_motion_.push_back({n.at("tag"), n.at("reason"), n.value("beats", 0)});
  } catch (const json::exception& e) {
    throw std::runtime_error(ip + ": malformed pack index (" + e.what() + ")");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(ip + ": " + e.what());
  } catch (const std::runtime_error& e) {
    const std::string w = e.what();
    if (w.rfind(dir, 0) == 0) throw;
    throw std::runtime_error(ip + ": " + w);
  }
  return p;
}

std::vector<std::string> MotionPack::caus() const {
  std::vector<std::string> t;
  for (const auto& [tag, i] : info_) t.push_back(tag);
  return t;
}

const CauInfo& MotionPack::info(const std::string& tag) const {
  auto it = info_.find(tag);
  if (it == info_.end()) throw std::out_of_range("CAU '" + tag + "' has no motion in the pack " + dir_);
  return it->second;
}

Motion MotionPack::clip(const std::string& tag) const {
  const CauInfo& i = info(tag);
  const auto& [file, off] = where_.at(tag);
  const unsigned char* p = reinterpret_cast<const unsigned char*>(file_bytes_.at(file).data()) + off;
  Motion m;
  m.skeleton = capture_skeletons_.at(i.capture);
  m.fps = fps_;
  m.resize(i.frames);
  const int J = m.joints();
  for (int f = 0; f < i.frames; ++f) {
    m.root_pos[static_cast<size_t>(f)] = Eigen::Vector3d(get_f32(p), get_f32(p + 4), get_f32(p + 8));
    p += 12;
    for (int j = 0; j < J; ++j, p += kQuatBytes) {
      std::uint64_t code = 0;
      for (size_t b = 0; b < kQuatBytes; ++b) code |= static_cast<std::uint64_t>(p[b]) << (8 * b);
      Eigen::Quaterniond q = dequantise_quat(code, bits_);
      if (f > 0) q = align_sign(q, m.q(f - 1, j));
      m.q(f, j) = q;
    }
  }
  return m;
}

Motion MotionPack::clip_on_default_skeleton(const std::string& tag) const {
  Motion m = clip(tag);
  const double from = leg_length(m.skeleton), to = leg_length(skeleton_);
  const double s = from > 0 && to > 0 ? to / from : 1.0;
  for (auto& r : m.root_pos) r *= s;
  m.skeleton = skeleton_;
  return m;
}

}  // namespace choreo::motion
