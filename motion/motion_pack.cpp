// Motion pack writer and loader: see motion_pack.h.
#include "motion/motion_pack.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/io.h"
#include "core/json_fields.h"
#include "core/json_read.h"
#include "core/text.h"
#include "motion/quat.h"

#ifndef CHOREO_DEFAULT_PACK
#define CHOREO_DEFAULT_PACK "assets/pack"
#endif

namespace choreo::motion {
namespace fs = std::filesystem;
using nlohmann::json;
namespace {

constexpr int kBits = 15;
constexpr int kVersion = 2;  // 2: per-file checksums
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


bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// Plausibility limits of a pack's fields: outside them a value is corruption, not data.
constexpr double kMinFps = 1, kMaxFps = 1000;
constexpr int kMaxBeats = 256, kMaxClipFrames = 1 << 20;

// The fields both the writer and the reader insist on for one clip.
void check_clip_fields(const std::string& tag, int frames, int beats, const std::vector<double>& kinematic_beats,
                       const std::vector<double>& anchors, double source_start, double source_end) {
  const std::string who = "CAU " + tag;
  if (frames < 2 || frames > kMaxClipFrames) throw std::invalid_argument(who + ": frames " + std::to_string(frames) + " is outside 2.." + std::to_string(kMaxClipFrames));
  if (beats < 1 || beats > kMaxBeats) throw std::invalid_argument(who + ": beats " + std::to_string(beats) + " is outside 1.." + std::to_string(kMaxBeats));
  if (anchors.size() != static_cast<size_t>(beats) + 1) throw std::invalid_argument(who + ": " + std::to_string(anchors.size()) + " beat anchors for " + std::to_string(beats) + " beats (expected beats + 1)");
  for (size_t k = 0; k < anchors.size(); ++k)
    if (!std::isfinite(anchors[k]) || anchors[k] < 0 || anchors[k] > frames - 1 || (k > 0 && !(anchors[k] > anchors[k - 1])))
      throw std::invalid_argument(who + ": beat anchors must increase within the clip's frames 0.." + std::to_string(frames - 1));
  for (double b : kinematic_beats)
    if (!std::isfinite(b) || b < 0 || b > frames - 1) throw std::invalid_argument(who + ": a kinematic beat lies outside the clip's frames");
  if (!std::isfinite(source_start) || !std::isfinite(source_end) || source_start < 0 || source_end < source_start)
    throw std::invalid_argument(who + ": source frame range is not finite and ordered");
}

// An integer field within [lo, hi]; a float, a huge or a negative value is refused before any
// conversion (json's own conversion of an out-of-range number is undefined).
long long get_int(const json& obj, const char* key, long long lo, long long hi) {
  const json& v = obj.at(key);
  auto refuse = [&](const char* why) { return std::runtime_error(std::string("'") + key + "' is " + v.dump() + ", " + why); };
  if (!v.is_number_integer()) throw refuse("not an integer");
  if (v.is_number_unsigned()) {
    const unsigned long long u = v.get<unsigned long long>();
    if (u > static_cast<unsigned long long>(hi)) throw refuse("out of range");
    return static_cast<long long>(u);
  }
  const long long x = v.get<long long>();
  if (x < lo || x > hi) throw refuse("out of range");
  return x;
}

// Every consumer of a pack (stitching, the inpainting model, BVH output) expects the solver's
// 21-joint hierarchy.
void check_dance_hierarchy(const Skeleton& s, const std::string& what) {
  const Skeleton t = dance_skeleton_topology();
  if (s.names != t.names || s.parents != t.parents)
    throw std::invalid_argument(what + " is not the 21-joint dance hierarchy (" + std::to_string(s.names.size()) + " joints)");
  s.check();
  for (size_t j = 0; j < s.offsets.size(); ++j)
    if (!finite(s.offsets[j]) || !finite(s.end_sites[j])) throw std::invalid_argument(what + ": offset of joint " + s.names[j] + " is not finite");
}

}  // namespace

void check_pack_name(const std::string& name, const std::string& what) {
  bool ok = !name.empty() && name.size() <= 64 && name[0] != '-';
  for (char c : name) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_');
  if (!ok) throw std::invalid_argument(what + " '" + shown(name) + "' is not 1-64 letters, digits, '-' or '_' (not starting with '-')");
}

void check_cau_tag(const std::string& tag) {
  check_pack_name(tag, "CAU tag");
  if (!std::isalpha(static_cast<unsigned char>(tag[0]))) throw std::invalid_argument("CAU tag '" + tag + "' does not start with a letter");
}

std::string cau_dance_type(const std::string& tag) { return tag.substr(0, tag.find('-')); }

double leg_length(const Skeleton& s) {
  const int knee = s.find("LeftShank"), ankle = s.find("LeftFoot");
  if (knee < 0 || ankle < 0) return 0;
  return s.offsets[static_cast<size_t>(knee)].norm() + s.offsets[static_cast<size_t>(ankle)].norm();
}

PackStats write_motion_pack(const CauLibrary& lib, const std::string& dir, const std::string& source_note) {
  if (lib.clips.empty()) throw std::runtime_error(dir + ": nothing to write (no clip has motion)");
  // Everything the reader checks is checked before the first byte is written, so no pack is
  // written that the reader would refuse, and a refused library leaves the folder untouched.
  try {
    std::set<std::string> tags;
    for (const CauClip& c : lib.clips) {
      check_cau_tag(c.tag);
      if (!tags.insert(c.tag).second) throw std::invalid_argument("CAU tag '" + c.tag + "' appears twice");
      if (c.dance_type != cau_dance_type(c.tag)) throw std::invalid_argument("CAU " + c.tag + ": dance type '" + c.dance_type + "' is not its tag's prefix");
      check_pack_name(c.capture, "CAU " + c.tag + ": capture name");
      if (!lib.skeletons.count(c.capture)) throw std::invalid_argument("CAU " + c.tag + ": no skeleton for capture " + c.capture);
      if (!(c.motion.fps >= kMinFps && c.motion.fps <= kMaxFps) || c.motion.fps != lib.clips.front().motion.fps)
        throw std::invalid_argument("CAU " + c.tag + ": frame rate differs from the first clip's or is outside 1-1000 fps");
      if (c.motion.skeleton.size() != lib.clips.front().motion.skeleton.size()) throw std::invalid_argument("CAU " + c.tag + ": joint count differs from the first clip's");
      for (const auto& r : c.motion.root_pos)
        if (!finite(r)) throw std::invalid_argument("CAU " + c.tag + ": root position is not finite");
      check_clip_fields(c.tag, c.motion.frames(), c.beats, c.kinematic_beats, c.beat_anchors, c.source_start, c.source_end);
    }
    for (const NoMotion& n : lib.no_motion) {
      check_cau_tag(n.tag);
      if (n.beats < 0 || n.beats > kMaxBeats) throw std::invalid_argument("CAU " + n.tag + ": beat count out of range");
      if (!tags.insert(n.tag).second) throw std::invalid_argument("CAU tag '" + n.tag + "' appears twice");
    }
    for (const auto& [name, sk] : lib.skeletons) {
      check_pack_name(name, "capture name");
      check_dance_hierarchy(sk, "capture " + name + "'s skeleton");
    }
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(dir + ": not written: " + e.what());
  }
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
  idx["version"] = kVersion;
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
  for (const auto& [name, bytes] : files) idx["files"][name] = {{"bytes", bytes.size()}, {"fnv1a64", hex64(fnv1a64(bytes))}};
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
  return parse(dir, choreo::read_file(dir + "/index.json"),
               [&](const std::string& name) { return choreo::read_file(dir + "/" + name); });
}

MotionPack MotionPack::parse(const std::string& dir, const std::string& index_text,
                             const std::function<std::string(const std::string& name)>& read_file) {
  const std::string ip = dir + "/index.json";
  MotionPack p;
  p.dir_ = dir;
  json idx;
  try {
    idx = json::parse(index_text);
  } catch (const json::exception& e) {
    throw std::runtime_error(ip + ": malformed pack index (" + json_error_words(e) + ")");
  }
  try {
    if (idx.at("format") != "choreo-motion-pack") throw std::runtime_error("not a choreo motion pack");
    if (idx.at("version") != kVersion)
      throw std::runtime_error("pack format version " + idx.at("version").dump() + ", this build reads version " + std::to_string(kVersion) +
                               " (rebuild the pack with `choreo mocap library`)");
    p.fps_ = idx.at("fps").get<double>();
    if (!(p.fps_ >= kMinFps && p.fps_ <= kMaxFps)) throw std::runtime_error("fps " + idx.at("fps").dump() + " is outside 1-1000");
    p.bits_ = static_cast<int>(get_int(idx, "quat_bits", 0, 64));
    if (p.bits_ != kBits) throw std::runtime_error("unsupported quat_bits");
    auto read_skel = [&](const std::string& what, const json& names, const json& parents, const json& off, const json& ends) {
      Skeleton s;
      s.names = names.get<std::vector<std::string>>();
      s.parents = json_integers(parents, what + " parents", -1, 1 << 20);
      s.offsets = unvecs(off);
      s.end_sites = unvecs(ends);
      check_dance_hierarchy(s, what);
      return s;
    };
    const json& sk = idx.at("skeleton");
    p.skeleton_ = read_skel("skeleton", sk.at("names"), sk.at("parents"), sk.at("offsets_mm"), sk.at("end_sites_mm"));
    for (const auto& [name, c] : idx.at("captures").items()) {
      check_pack_name(name, "capture name");
      p.capture_skeletons_[name] = read_skel("capture " + name, sk.at("names"), sk.at("parents"), c.at("offsets_mm"), c.at("end_sites_mm"));
    }
    // Every clip file is listed with its size and checksum; a file that differs is refused whole.
    for (const auto& [file, f] : idx.at("files").items()) {
      if (file.rfind("clips_", 0) != 0 || file.size() <= 10 || file.compare(file.size() - 4, 4, ".bin") != 0)
        throw std::runtime_error("lists '" + file + "', which is not a clips_<type>.bin file");
      check_pack_name(file.substr(6, file.size() - 10), "clip file type");
      std::string bytes = read_file(file);
      if (static_cast<long long>(bytes.size()) != get_int(f, "bytes", 0, 1ll << 40))
        throw std::runtime_error(dir + "/" + file + ": " + std::to_string(bytes.size()) + " bytes, the index says " + f.at("bytes").dump() + " (truncated or replaced)");
      if (hex64(fnv1a64(bytes)) != f.at("fnv1a64").get<std::string>())
        throw std::runtime_error(dir + "/" + file + ": checksum mismatch (the file is corrupt or does not belong to this index)");
      p.file_bytes_[file] = std::move(bytes);
    }
    const size_t frame_bytes = 12 + kQuatBytes * p.skeleton_.names.size();
    const json& caus = json_field(idx, "caus");
    if (!caus.is_array()) throw std::runtime_error("caus is not an array");
    for (size_t k = 0; k < caus.size(); ++k) try {
      const json& c = caus[k];
      CauInfo i;
      i.tag = json_string(c, "tag");
      check_cau_tag(i.tag);
      if (p.info_.count(i.tag)) throw std::runtime_error("CAU tag '" + i.tag + "' appears twice");
      i.dance_type = json_string(c, "dance_type");
      i.capture = json_string(c, "capture");
      i.beats = static_cast<int>(get_int(c, "beats", 1, kMaxBeats));
      i.frames = static_cast<int>(get_int(c, "frames", 2, kMaxClipFrames));
      i.source_start = c.at("source_start");
      i.source_end = c.at("source_end");
      i.kinematic_beats = c.at("kinematic_beats").get<std::vector<double>>();
      i.beat_anchors = c.at("beat_anchors").get<std::vector<double>>();
      check_clip_fields(i.tag, i.frames, i.beats, i.kinematic_beats, i.beat_anchors, i.source_start, i.source_end);
      if (!p.capture_skeletons_.count(i.capture)) throw std::runtime_error("CAU " + i.tag + " names unknown capture " + i.capture);
      const std::string file = json_string(c, "file");
      if (!p.file_bytes_.count(file)) throw std::runtime_error("CAU " + i.tag + " names " + file + ", which the index does not list");
      const size_t off = static_cast<size_t>(get_int(c, "offset", 0, 1ll << 40));
      const size_t need = static_cast<size_t>(i.frames) * frame_bytes;
      if (off > p.file_bytes_[file].size() || need > p.file_bytes_[file].size() - off)
        throw std::runtime_error("CAU " + i.tag + " runs past the end of " + file + " (truncated pack?)");
      p.where_[i.tag] = {file, off};
      p.info_[i.tag] = i;
    } catch (const json::exception& e) {  // a field of the wrong type: say which entry
      throw std::runtime_error("caus[" + std::to_string(k) + "]: " + json_error_words(e));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error("caus[" + std::to_string(k) + "]: " + e.what());
    }
    std::set<std::string> without_motion;
    for (const auto& n : idx.at("no_motion")) {
      NoMotion nm{json_string(n, "tag"), json_string(n, "reason"), static_cast<int>(get_int(n, "beats", 0, kMaxBeats))};
      check_cau_tag(nm.tag);
      if (p.info_.count(nm.tag) || !without_motion.insert(nm.tag).second) throw std::runtime_error("CAU tag '" + nm.tag + "' appears twice");
      p.no_motion_.push_back(nm);
    }
  } catch (const json::exception& e) {
    throw std::runtime_error(ip + ": malformed pack index (" + json_error_words(e) + ")");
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
    if (!finite(m.root_pos[static_cast<size_t>(f)]))
      throw std::runtime_error(dir_ + "/" + file + ": CAU " + tag + " frame " + std::to_string(f) + ": root position is not finite");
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
