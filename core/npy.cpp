// The .npy reader (see npy.h). The header is a Python dict literal, e.g.
//   {'descr': '<f4', 'fortran_order': False, 'shape': (266, 25), }
// padded with spaces to a multiple of 64 bytes and ended by '\n'. Only the three keys numpy writes are
// read, each by a small scanner, not a general literal parser.
#include "core/npy.h"

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "core/io.h"

namespace choreo {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throw std::runtime_error(path + ": " + problem);
}

// The text after "'key':" (spaces skipped), or npos.
size_t value_of(const std::string& h, const char* key) {
  const std::string k = std::string("'") + key + "'";
  size_t p = h.find(k);
  if (p == std::string::npos) return p;
  p = h.find(':', p + k.size());
  if (p == std::string::npos) return p;
  ++p;
  while (p < h.size() && h[p] == ' ') ++p;
  return p;
}

}  // namespace

NpyHeader parse_npy_header(const std::string& bytes, const std::string& path) {
  if (bytes.size() < 10 || std::memcmp(bytes.data(), "\x93NUMPY", 6) != 0) fail(path, "not a .npy file (bad magic)");
  const int major = static_cast<unsigned char>(bytes[6]);
  size_t len = 0, start = 0;
  if (major == 1) {
    len = static_cast<unsigned char>(bytes[8]) | size_t(static_cast<unsigned char>(bytes[9])) << 8;
    start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) fail(path, "truncated .npy header");
    for (int i = 0; i < 4; ++i) len |= size_t(static_cast<unsigned char>(bytes[size_t(8 + i)])) << (8 * i);
    start = 12;
  } else {
    fail(path, "unsupported .npy format version " + std::to_string(major));
  }
  if (bytes.size() < start + len) fail(path, "truncated .npy header");
  const std::string h = bytes.substr(start, len);
  NpyHeader r;
  r.data_offset = start + len;
  size_t p = value_of(h, "descr");
  if (p == std::string::npos || p >= h.size() || (h[p] != '\'' && h[p] != '"'))
    fail(path, ".npy header has no 'descr'");
  const size_t q = h.find(h[p], p + 1);
  if (q == std::string::npos) fail(path, ".npy header: unterminated 'descr'");
  r.descr = h.substr(p + 1, q - p - 1);
  if (r.descr != "<f4" && r.descr != "<f8")
    fail(path, "dtype '" + r.descr + "' is not supported (need little-endian float32 '<f4' or float64 '<f8')");
  p = value_of(h, "fortran_order");
  if (p == std::string::npos) fail(path, ".npy header has no 'fortran_order'");
  if (h.compare(p, 4, "True") == 0) fail(path, "Fortran-order arrays are not supported (save with C order)");
  if (h.compare(p, 5, "False") != 0) fail(path, ".npy header: 'fortran_order' is neither True nor False");
  p = value_of(h, "shape");
  if (p == std::string::npos || p >= h.size() || h[p] != '(') fail(path, ".npy header has no 'shape' tuple");
  const size_t e = h.find(')', p);
  if (e == std::string::npos) fail(path, ".npy header: unterminated 'shape'");
  for (size_t i = p + 1; i < e;) {
    while (i < e && (h[i] == ' ' || h[i] == ',')) ++i;
    if (i >= e) break;
    if (!std::isdigit(static_cast<unsigned char>(h[i]))) fail(path, ".npy header: bad 'shape' " + h.substr(p, e - p + 1));
    index_t v = 0;
    while (i < e && std::isdigit(static_cast<unsigned char>(h[i]))) {
      v = v * 10 + (h[i] - '0');
      if (v > (index_t(1) << 40)) fail(path, ".npy header: absurd dimension in 'shape'");
      ++i;
    }
    r.shape.push_back(v);
  }
  return r;
}

Tensor read_npy(const std::string& path) {
  const std::string bytes = read_file(path);
  const NpyHeader h = parse_npy_header(bytes, path);
  if (h.shape.size() > 4) fail(path, std::to_string(h.shape.size()) + "-d array (at most 4 dims are supported)");
  index_t n = 1;
  for (index_t d : h.shape) n *= d;
  const size_t item = h.descr == "<f4" ? 4 : 8;
  const size_t want = h.data_offset + size_t(n) * item;
  if (bytes.size() != want)
    fail(path, "holds " + std::to_string(bytes.size() - h.data_offset) + " data bytes, its shape needs " +
                   std::to_string(size_t(n) * item) + (bytes.size() < want ? " (truncated)" : ""));
  const Shape s = h.shape.empty() ? Shape{1} : Shape::of(h.shape);
  Tensor t = Tensor::empty(s);
  const char* src = bytes.data() + h.data_offset;
  for (index_t i = 0; i < n; ++i) {
    double v;
    if (item == 4) {
      float f;
      std::memcpy(&f, src + 4 * i, 4);
      v = f;
    } else {
      std::memcpy(&v, src + 8 * i, 8);
    }
    if (!std::isfinite(v)) fail(path, "value " + std::to_string(i) + " is not finite");
    t.data()[i] = static_cast<real>(v);
  }
  return t;
}

}  // namespace choreo
