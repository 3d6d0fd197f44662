// BVH import: see bvh.h. A small tokenizer that tracks line numbers, a recursive reader for the
// hierarchy (depth and joint count bounded) and a reader for the frame values that checks the
// count against what the file actually holds before allocating.
#include "motion/bvh.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/io.h"
#include "motion/quat.h"

namespace choreo::motion {
namespace {

struct Tokens {
  const std::string& s;
  const std::string& name;
  size_t pos = 0;
  int line = 1;
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(name + ": line " + std::to_string(line) + ": " + what);
  }
  bool next(std::string& tok) {
    while (pos < s.size() && std::isspace(static_cast<unsigned char>(s[pos]))) {
      if (s[pos] == '\n') ++line;
      ++pos;
    }
    if (pos >= s.size()) return false;
    const size_t b = pos;
    while (pos < s.size() && !std::isspace(static_cast<unsigned char>(s[pos]))) ++pos;
    tok.assign(s, b, pos - b);
    return true;
  }
  std::string take(const char* what) {
    std::string t;
    if (!next(t)) fail(std::string("unexpected end of file, expected ") + what);
    return t;
  }
  void expect(const char* word) {
    const std::string t = take(word);
    if (t != word) fail(std::string("expected '") + word + "', found '" + t.substr(0, 40) + "'");
  }
  double number(const char* what) {
    const std::string t = take(what);
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0') fail(std::string("expected a number for ") + what + ", found '" + t.substr(0, 40) + "'");
    if (!std::isfinite(v)) fail(std::string("non-finite value for ") + what);
    return v;
  }
};

struct JointChannels {
  std::vector<int> kinds;  // 0..2 position x/y/z, 3..5 rotation x/y/z
};

constexpr int kMaxJoints = 4096, kMaxDepth = 256;

void read_joint(Tokens& t, Skeleton& s, std::vector<JointChannels>& ch, int parent, int depth) {
  if (depth > kMaxDepth) t.fail("hierarchy nested too deeply");
  if (s.size() >= kMaxJoints) t.fail("too many joints");
  const std::string name = t.take("a joint name");
  const int j = s.size();
  s.names.push_back(name);
  s.parents.push_back(parent);
  s.offsets.emplace_back(0, 0, 0);
  s.end_sites.emplace_back(0, 0, 0);
  ch.emplace_back();
  t.expect("{");
  bool have_offset = false;
  for (;;) {
    const std::string k = t.take("'}'");
    if (k == "}") break;
    if (k == "OFFSET") {
      Eigen::Vector3d o;
      for (int a = 0; a < 3; ++a) o[a] = t.number("OFFSET");
      s.offsets[static_cast<size_t>(j)] = o;
      have_offset = true;
    } else if (k == "CHANNELS") {
      const double n = t.number("the channel count");
      if (n < 0 || n > 6 || n != std::floor(n)) t.fail("joint " + name + " has an invalid channel count");
      for (int i = 0; i < static_cast<int>(n); ++i) {
        const std::string c = t.take("a channel name");
        static const char* names[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
        int kind = -1;
        for (int q = 0; q < 6; ++q)
          if (c == names[q]) kind = q;
        if (kind < 0) t.fail("joint " + name + ": unknown channel '" + c.substr(0, 40) + "'");
        if (kind < 3 && parent >= 0) t.fail("joint " + name + " has position channels (only the root may)");
        for (int e : ch[static_cast<size_t>(j)].kinds)
          if (e == kind) t.fail("joint " + name + " repeats channel " + c);
        ch[static_cast<size_t>(j)].kinds.push_back(kind);
      }
    } else if (k == "JOINT") {
      read_joint(t, s, ch, j, depth + 1);
    } else if (k == "End") {
      t.expect("Site");
      t.expect("{");
      t.expect("OFFSET");
      Eigen::Vector3d o;
      for (int a = 0; a < 3; ++a) o[a] = t.number("End Site OFFSET");
      s.end_sites[static_cast<size_t>(j)] = o;
      t.expect("}");
    } else {
      t.fail("unexpected '" + k.substr(0, 40) + "' in joint " + name);
    }
  }
  if (!have_offset) t.fail("joint " + name + " has no OFFSET");
}

}  // namespace

Motion parse_bvh(const std::string& text, const std::string& name, const BvhOptions& opt) {
  if (text.empty()) throw std::runtime_error(name + ": empty file (not a BVH file)");
  Tokens t{text, name};
  std::string tok;
  if (!t.next(tok) || tok != "HIERARCHY") t.fail("not a BVH file (it does not start with HIERARCHY)");
  t.expect("ROOT");
  Motion m;
  std::vector<JointChannels> ch;
  read_joint(t, m.skeleton, ch, -1, 0);
  const std::string after = t.take("MOTION");
  if (after == "ROOT") t.fail("more than one ROOT (only single-root files are read)");
  if (after != "MOTION") t.fail("expected 'MOTION', found '" + after.substr(0, 40) + "'");
  t.expect("Frames:");
  const double frames = t.number("Frames");
  if (frames < 0 || frames != std::floor(frames) || frames > 1e8) t.fail("invalid frame count");
  t.expect("Frame");
  t.expect("Time:");
  const double ft = t.number("Frame Time");
  if (!(ft > 0) || ft > 10) t.fail("invalid Frame Time " + std::to_string(ft));
  m.fps = 1.0 / ft;

  size_t per_frame = 0;
  for (auto& c : ch) per_frame += c.kinds.size();
  // Each value takes at least two bytes (a digit and a separator): reject counts the file cannot hold.
  const double need = frames * static_cast<double>(per_frame);
  if (need * 2 > static_cast<double>(text.size() - t.pos) + 2) t.fail("truncated: " + std::to_string(static_cast<long long>(frames)) + " frames declared but the file is too short");

  if (per_frame == 0 && frames > 0) t.fail("no joint has channels, so the frames hold nothing");
  // Joints without channels cost no frame values: bound the pose storage by the input size too.
  if (frames * static_cast<double>(m.skeleton.size()) > std::max(1e6, 4.0 * static_cast<double>(text.size())))
    t.fail("too many frames x joints for the size of the file");
  const double to_mm = 1.0 / opt.units_per_mm;
  const Eigen::Quaterniond c = opt.y_up ? Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX())) : Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond ci = c.conjugate();
  for (auto& o : m.skeleton.offsets) o = ci * o * to_mm;
  for (auto& o : m.skeleton.end_sites) o = ci * o * to_mm;
  const int F = static_cast<int>(frames), J = m.skeleton.size();
  m.resize(F);
  for (int f = 0; f < F; ++f) {
    Eigen::Vector3d root = Eigen::Vector3d::Zero();
    bool root_has_pos = false;
    for (int j = 0; j < J; ++j) {
      Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
      for (int kind : ch[static_cast<size_t>(j)].kinds) {
        const double v = t.number("a frame value");
        if (kind < 3) {
          root[kind] = v;
          root_has_pos = true;
        } else {
          q = q * Eigen::Quaterniond(Eigen::AngleAxisd(v * M_PI / 180.0, Eigen::Vector3d::Unit(kind - 3)));
        }
      }
      q = (ci * q * c).normalized();
      if (f > 0) q = align_sign(q, m.q(f - 1, j));
      m.q(f, j) = q;
    }
    m.root_pos[static_cast<size_t>(f)] = root_has_pos ? Eigen::Vector3d(ci * root * to_mm) : Eigen::Vector3d(ci * m.skeleton.offsets[0] * 0.0);
    if (!root_has_pos) m.root_pos[static_cast<size_t>(f)] = m.skeleton.offsets[0];
  }
  if (t.next(tok)) t.fail("unexpected data after the last frame ('" + tok.substr(0, 40) + "')");
  // Root offset is folded into the root position (our motions keep the root offset zero).
  if (!ch[0].kinds.empty()) {
    bool pos = false;
    for (int k : ch[0].kinds) pos = pos || k < 3;
    if (pos) for (auto& p : m.root_pos) p += m.skeleton.offsets[0];
  }
  m.skeleton.offsets[0].setZero();
  return m;
}

Motion read_bvh(const std::string& path, const BvhOptions& opt) {
  choreo::require_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_bvh(ss.str(), path, opt);
}

}  // namespace choreo::motion
