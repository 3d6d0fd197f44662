// BVH export: see bvh.h.
#include "motion/bvh.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "core/io.h"
#include "motion/quat.h"

namespace choreo::motion {
namespace {

// World change Z-up -> Y-up: (x, y, z) -> (x, z, -y), a rotation of -90 degrees about X.
Eigen::Quaterniond to_file_frame(const BvhOptions& opt) {
  return opt.y_up ? Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX())) : Eigen::Quaterniond::Identity();
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6f", std::abs(v) < 5e-7 ? 0.0 : v);
  return b;
}

void write_joint(std::ostringstream& os, const Motion& m, int j, int depth, const Eigen::Quaterniond& c, const BvhOptions& opt,
                 std::vector<int>& dfs) {
  const std::string ind(static_cast<size_t>(depth) * 2, ' ');
  const Eigen::Vector3d off = c * m.skeleton.offsets[static_cast<size_t>(j)] * opt.units_per_mm;
  os << ind << (j == 0 ? "ROOT " : "JOINT ") << m.skeleton.names[static_cast<size_t>(j)] << "\n" << ind << "{\n";
  os << ind << "  OFFSET " << num(off.x()) << " " << num(off.y()) << " " << num(off.z()) << "\n";
  os << ind << "  CHANNELS " << (j == 0 ? "6 Xposition Yposition Zposition" : "3");
  for (char a : opt.order) os << " " << a << "rotation";
  os << "\n";
  dfs.push_back(j);
  const auto kids = m.skeleton.children(j);
  for (int k : kids) write_joint(os, m, k, depth + 1, c, opt, dfs);
  if (kids.empty()) {
    const Eigen::Vector3d e = c * m.skeleton.end_sites[static_cast<size_t>(j)] * opt.units_per_mm;
    os << ind << "  End Site\n" << ind << "  {\n" << ind << "    OFFSET " << num(e.x()) << " " << num(e.y()) << " " << num(e.z()) << "\n"
       << ind << "  }\n";
  }
  os << ind << "}\n";
}

}  // namespace

std::string format_bvh(const Motion& m, const BvhOptions& opt) {
  m.skeleton.check();
  if (!(m.fps > 0) || !std::isfinite(m.fps)) throw std::invalid_argument("BVH export: invalid frame rate");
  from_euler(Eigen::Vector3d::Zero(), opt.order);  // validates the order
  const Eigen::Quaterniond c = to_file_frame(opt), ci = c.conjugate();
  std::ostringstream os;
  os << "HIERARCHY\n";
  std::vector<int> dfs;
  write_joint(os, m, 0, 0, c, opt, dfs);
  char ft[64];
  std::snprintf(ft, sizeof ft, "%.8f", 1.0 / m.fps);
  os << "MOTION\nFrames: " << m.frames() << "\nFrame Time: " << ft << "\n";
  std::vector<Eigen::Vector3d> prev(static_cast<size_t>(m.joints()), Eigen::Vector3d::Zero());
  for (int f = 0; f < m.frames(); ++f) {
    const Eigen::Vector3d p = c * m.root_pos[static_cast<size_t>(f)] * opt.units_per_mm;
    os << num(p.x()) << " " << num(p.y()) << " " << num(p.z());
    for (int j : dfs) {
      const Eigen::Quaterniond q = c * m.q(f, j) * ci;
      Eigen::Vector3d e = to_euler_near(q, opt.order, prev[static_cast<size_t>(j)]);
      prev[static_cast<size_t>(j)] = e;
      e *= 180.0 / M_PI;
      os << " " << num(e[0]) << " " << num(e[1]) << " " << num(e[2]);
    }
    os << "\n";
  }
  return os.str();
}

void write_bvh(const std::string& path, const Motion& m, const BvhOptions& opt) { choreo::write_file_atomic(path, format_bvh(m, opt)); }

}  // namespace choreo::motion
