// C3D reader: see c3d.h. Layout (C3D.org user guide): the file is a sequence of 512-byte blocks.
// Block 1 is the header (16-bit words: parameter block, point count, analog samples per frame, first
// and last frame, scale, data start block, frame rate). The parameter section starts at the block the
// header names; its 4-byte preamble carries the processor type; then come group and parameter
// records linked by 16-bit "next record" offsets. The data section holds, per frame, X Y Z and a
// residual word for each point (int16 or float32) followed by the analog samples.
#include "motion/c3d.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/io.h"

namespace choreo::motion {
namespace {

constexpr size_t kBlock = 512;

// Little-endian reads with a bounds check against the whole file (Intel byte order).
class Bytes {
 public:
  Bytes(const std::uint8_t* p, size_t n, const std::string& name) : p_(p), n_(n), name_(name) {}
  [[noreturn]] void fail(const std::string& what) const { throw std::runtime_error(name_ + ": " + what); }
  void need(size_t off, size_t len, const char* what) const {
    if (off > n_ || len > n_ - off) {
      std::ostringstream os;
      os << "truncated C3D: " << what << " needs bytes " << off << ".." << off + len << " but the file has " << n_;
      fail(os.str());
    }
  }
  std::uint8_t u8(size_t off, const char* what) const { need(off, 1, what); return p_[off]; }
  std::int8_t i8(size_t off, const char* what) const { return static_cast<std::int8_t>(u8(off, what)); }
  std::uint16_t u16(size_t off, const char* what) const {
    need(off, 2, what);
    return static_cast<std::uint16_t>(p_[off] | (p_[off + 1] << 8));
  }
  std::int16_t i16(size_t off, const char* what) const { return static_cast<std::int16_t>(u16(off, what)); }
  float f32(size_t off, const char* what) const {
    need(off, 4, what);
    std::uint32_t u = static_cast<std::uint32_t>(p_[off]) | (static_cast<std::uint32_t>(p_[off + 1]) << 8) |
                      (static_cast<std::uint32_t>(p_[off + 2]) << 16) | (static_cast<std::uint32_t>(p_[off + 3]) << 24);
    float f;
    std::memcpy(&f, &u, 4);
    return f;
  }
  const std::uint8_t* ptr(size_t off) const { return p_ + off; }
  size_t size() const { return n_; }

 private:
  const std::uint8_t* p_;
  size_t n_;
  const std::string& name_;
};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}
std::string rtrim(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  return s;
}

// Walks the group/parameter records. Returns parameters keyed "GROUP:NAME".
std::map<std::string, C3dParameter> read_parameters(const Bytes& b, size_t start, size_t end) {
  std::map<int, std::string> group_names;
  struct Pending { int group; std::string name; C3dParameter p; };
  std::vector<Pending> pending;
  size_t off = start;
  for (int guard = 0; guard < 100000; ++guard) {
    if (off + 2 > end) break;  // ran off the section without a terminator: take what we have
    const int name_len = std::abs(static_cast<int>(b.i8(off, "parameter name length")));
    const int id = b.i8(off + 1, "parameter group id");
    if (name_len == 0 || id == 0) break;  // end of the parameter records
    b.need(off + 2, static_cast<size_t>(name_len) + 2, "parameter name");
    std::string name = upper(std::string(reinterpret_cast<const char*>(b.ptr(off + 2)), static_cast<size_t>(name_len)));
    const size_t link_at = off + 2 + static_cast<size_t>(name_len);
    const int next = b.i16(link_at, "parameter link");
    size_t body = link_at + 2;
    if (id < 0) {
      group_names[-id] = rtrim(name);
    } else {
      C3dParameter p;
      p.type = b.i8(body, "parameter type");
      if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4)
        b.fail("parameter " + name + " has invalid data type " + std::to_string(p.type));
      const int ndims = b.u8(body + 1, "parameter dimension count");
      if (ndims > 7) b.fail("parameter " + name + " has " + std::to_string(ndims) + " dimensions (at most 7 allowed)");
      size_t count = 1;
      for (int d = 0; d < ndims; ++d) {
        const int dim = b.u8(body + 2 + static_cast<size_t>(d), "parameter dimension");
        p.dims.push_back(dim);
        count *= static_cast<size_t>(dim);
      }
      const size_t bytes = count * static_cast<size_t>(std::abs(p.type));
      const size_t data_at = body + 2 + static_cast<size_t>(ndims);
      if (data_at > end || bytes > end - data_at) b.fail("parameter " + name + " data runs past the parameter section");
      b.need(data_at, bytes, "parameter data");
      p.data.assign(b.ptr(data_at), b.ptr(data_at) + bytes);
      pending.push_back({id, rtrim(name), std::move(p)});
    }
    if (next == 0) break;
    if (next < 0) b.fail("parameter " + name + " has a negative link to the next record");
    off = link_at + static_cast<size_t>(next);
    if (off >= end) break;
  }
  std::map<std::string, C3dParameter> out;
  for (auto& q : pending) {
    auto g = group_names.find(q.group);
    std::string group = g == group_names.end() ? "GROUP" + std::to_string(q.group) : g->second;
    out[group + ":" + q.name] = std::move(q.p);
  }
  return out;
}

double units_to_mm(const std::string& units, const std::string& name) {
  const std::string u = upper(units);
  if (u.empty() || u == "MM") return 1.0;
  if (u == "CM") return 10.0;
  if (u == "M") return 1000.0;
  throw std::runtime_error(name + ": unsupported POINT:UNITS '" + units + "' (mm, cm or m expected)");
}

// Counts stored as int16 are really unsigned (files past 32767 frames); floats are taken as they
// are (NaN and negatives are caught by the callers' range checks).
double count_value(const C3dParameter& p) {
  const double v = p.number();
  if (p.type == 2) return static_cast<std::uint16_t>(static_cast<std::int16_t>(v));
  return std::isfinite(v) ? v : -1;
}

}  // namespace

int C3dParameter::count() const {
  int n = 1;
  for (int d : dims) n *= d;
  return n;
}

double C3dParameter::number(int i) const {
  if (i < 0 || i >= count()) throw std::out_of_range("C3D parameter index out of range");
  const std::uint8_t* q = data.data() + static_cast<size_t>(i) * static_cast<size_t>(std::abs(type));
  switch (type) {
    case 1: return q[0];
    case -1: return q[0];
    case 2: return static_cast<std::int16_t>(q[0] | (q[1] << 8));
    case 4: {
      std::uint32_t u = q[0] | (q[1] << 8) | (q[2] << 16) | (static_cast<std::uint32_t>(q[3]) << 24);
      float f;
      std::memcpy(&f, &u, 4);
      return f;
    }
  }
  return 0;
}

std::vector<std::string> C3dParameter::strings() const {
  std::vector<std::string> out;
  if (type != -1) return out;
  if (dims.empty()) return {rtrim(std::string(data.begin(), data.end()))};
  const size_t len = static_cast<size_t>(dims[0]);
  if (len == 0) return out;
  for (size_t at = 0; at + len <= data.size(); at += len)
    out.push_back(rtrim(std::string(data.begin() + static_cast<long>(at), data.begin() + static_cast<long>(at + len))));
  return out;
}

C3dFile parse_c3d(const std::uint8_t* bytes, size_t size, const std::string& name) {
  Bytes b(bytes, size, name);
  if (size == 0) b.fail("empty file (not a C3D file)");
  if (size < kBlock) b.fail("truncated C3D: " + std::to_string(size) + " bytes, shorter than the 512-byte header");
  const int param_block = b.u8(0, "header");
  if (b.u8(1, "header") != 0x50) b.fail("not a C3D file (header key byte is not 0x50)");
  if (param_block < 2) b.fail("invalid C3D header: parameter section at block " + std::to_string(param_block));

  // Parameter section preamble: [reserved, 0x50?, block count, processor type].
  const size_t pstart = (static_cast<size_t>(param_block) - 1) * kBlock;
  b.need(pstart, 4, "parameter section preamble");
  const int nblocks = b.u8(pstart + 2, "parameter block count");
  const int proc = b.u8(pstart + 3, "processor type");
  if (proc == 85) b.fail("DEC (VAX) processor type is not supported (only Intel C3D files are read)");
  if (proc == 86) b.fail("SGI/MIPS (big-endian) processor type is not supported (only Intel C3D files are read)");
  if (proc != 84) b.fail("unknown C3D processor type " + std::to_string(proc) + " (only Intel, 84, is read)");
  if (nblocks == 0) b.fail("invalid C3D: parameter section has 0 blocks");
  const size_t pend = pstart + static_cast<size_t>(nblocks) * kBlock;
  b.need(pstart, pend - pstart, "parameter section");

  C3dFile c;
  c.path = name;
  c.processor = "Intel";
  c.parameters = read_parameters(b, pstart + 4, pend);
  auto param = [&](const std::string& key) -> const C3dParameter* {
    auto it = c.parameters.find(key);
    return it == c.parameters.end() || it->second.count() == 0 ? nullptr : &it->second;
  };

  // Header words (1-based in the spec): 2 points, 3 analog per frame, 4 first, 5 last, 7-8 scale,
  // 9 data start block, 11-12 rate.
  int npoints = b.u16(2, "header");
  const size_t analog_per_frame = b.u16(4, "header");
  c.first_frame = b.u16(6, "header");
  const int last_frame = b.u16(8, "header");
  c.scale = b.f32(12, "header");
  size_t data_block = b.u16(16, "header");
  c.rate_hz = b.f32(20, "header");

  if (const C3dParameter* p = param("POINT:USED")) {
    const double used = count_value(*p);
    if (used != npoints)
      b.fail("POINT:USED (" + std::to_string(static_cast<long long>(used)) + ") disagrees with the header's point count (" + std::to_string(npoints) + ")");
  }
  if (const C3dParameter* p = param("POINT:SCALE")) c.scale = p->number();
  if (const C3dParameter* p = param("POINT:RATE")) c.rate_hz = p->number();
  if (const C3dParameter* p = param("POINT:DATA_START")) {
    const double v = count_value(*p);
    if (v < 1 || v > 65535) b.fail("invalid POINT:DATA_START " + std::to_string(v));
    data_block = static_cast<size_t>(v);
  }
  if (const C3dParameter* p = param("POINT:UNITS")) {
    auto s = p->strings();
    if (!s.empty()) c.units = s[0];
  }
  if (!std::isfinite(c.scale) || c.scale == 0) b.fail("invalid POINT:SCALE (" + std::to_string(c.scale) + ")");
  if (!std::isfinite(c.rate_hz) || c.rate_hz <= 0 || c.rate_hz > 100000)
    b.fail("invalid frame rate " + std::to_string(c.rate_hz) + " Hz");

  long frames = static_cast<long>(last_frame) - static_cast<long>(c.first_frame) + 1;
  if (const C3dParameter* p = param("POINT:FRAMES")) {  // files past 65535 frames store it as float
    const double f = count_value(*p);
    if (std::isfinite(f) && f > frames && f < 1e9) frames = static_cast<long>(f);
  }
  if (frames < 0) b.fail("invalid frame range " + std::to_string(c.first_frame) + ".." + std::to_string(last_frame));
  if (npoints == 0) b.fail("the file holds no 3D points");

  // Labels: LABELS then LABELS2, LABELS3... for files with more than 255 points.
  std::vector<std::string> labels;
  for (const char* key : {"POINT:LABELS", "POINT:LABELS2", "POINT:LABELS3", "POINT:LABELS4"})
    if (const C3dParameter* p = param(key))
      for (auto& s : p->strings()) labels.push_back(s);
  labels.resize(static_cast<size_t>(npoints));
  for (int i = 0; i < npoints; ++i)
    if (labels[static_cast<size_t>(i)].empty()) labels[static_cast<size_t>(i)] = "POINT" + std::to_string(i + 1);
  c.labels = labels;

  const bool is_float = c.scale < 0;
  const size_t word = is_float ? 4 : 2;
  const size_t frame_bytes = static_cast<size_t>(npoints) * 4 * word + analog_per_frame * word;
  if (data_block < 2) b.fail("invalid DATA_START block " + std::to_string(data_block));
  const size_t data_at = (data_block - 1) * kBlock;
  if (data_at < pend) b.fail("DATA_START (block " + std::to_string(data_block) + ") lies inside the parameter section");
  const size_t need = static_cast<size_t>(frames) * frame_bytes;
  if (data_at > size || need > size - data_at) {
    std::ostringstream os;
    os << "truncated C3D: " << frames << " frames of " << npoints << " points need " << need << " bytes of data from byte "
       << data_at << ", but the file has " << size;
    b.fail(os.str());
  }
  const double to_mm = units_to_mm(c.units, name);
  c.frames = static_cast<int>(frames);
  c.points.assign(static_cast<size_t>(frames) * static_cast<size_t>(npoints), Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  c.valid.assign(c.points.size(), 0);
  const double int_scale = std::abs(c.scale) * to_mm;
  for (long f = 0; f < frames; ++f) {
    size_t at = data_at + static_cast<size_t>(f) * frame_bytes;
    for (int p = 0; p < npoints; ++p, at += 4 * word) {
      double x, y, z;
      bool ok;
      if (is_float) {
        x = b.f32(at, "point data"); y = b.f32(at + 4, "point data"); z = b.f32(at + 8, "point data");
        float r = b.f32(at + 12, "point data");
        // Word 4 is a float holding a signed 16-bit value (camera mask | residual): < 0 means unseen.
        ok = std::isfinite(r) && r >= 0;
        x *= to_mm; y *= to_mm; z *= to_mm;
      } else {
        x = b.i16(at, "point data") * int_scale; y = b.i16(at + 2, "point data") * int_scale; z = b.i16(at + 4, "point data") * int_scale;
        ok = b.i16(at + 6, "point data") >= 0;
      }
      if (!ok) continue;
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        b.fail("non-finite coordinate (NaN or infinity) for marker " + c.labels[static_cast<size_t>(p)] + " at frame " + std::to_string(f));
      const size_t k = static_cast<size_t>(f) * static_cast<size_t>(npoints) + static_cast<size_t>(p);
      c.points[k] = Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
      c.valid[k] = 1;
    }
  }
  return c;
}

C3dFile read_c3d(const std::string& path) {
  choreo::require_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(path + ": read error");
  return parse_c3d(bytes.data(), bytes.size(), path);
}

}  // namespace choreo::motion
