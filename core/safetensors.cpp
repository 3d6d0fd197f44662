// safetensors reading and writing (see safetensors.h). The reader trusts nothing in the file: every
// length, offset and shape is checked against the real file size before a byte of data is touched,
// so a truncated, corrupt or hostile file gives one clear error line instead of a crash.
#include "core/safetensors.h"

#include <fcntl.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "core/json_read.h"
#include "core/text.h"

namespace choreo {

namespace {

using ojson = nlohmann::ordered_json;

// A header bigger than this is refused outright (the reference implementation's limit too).
constexpr std::uint64_t kMaxHeaderBytes = 100ull << 20;

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throw std::runtime_error(path + ": " + problem);
}

// ---- dtype conversion ---------------------------------------------------------------------------

float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  std::uint32_t exp = (h >> 10) & 0x1Fu;
  std::uint32_t mant = h & 0x3FFu;
  std::uint32_t bits;
  if (exp == 0) {
    if (mant == 0) {
      bits = sign;  // ±0
    } else {        // subnormal: renormalise
      exp = 127 - 15 + 1;
      while ((mant & 0x400u) == 0) {
        mant <<= 1;
        --exp;
      }
      mant &= 0x3FFu;
      bits = sign | (exp << 23) | (mant << 13);
    }
  } else if (exp == 31) {
    bits = sign | 0x7F800000u | (mant << 13);  // inf / nan
  } else {
    bits = sign | ((exp + 127 - 15) << 23) | (mant << 13);
  }
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

float bf16_to_float(std::uint16_t b) {
  const std::uint32_t bits = static_cast<std::uint32_t>(b) << 16;
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

int dtype_size(const std::string& dtype) {
  if (dtype == "F32") return 4;
  if (dtype == "F64") return 8;
  if (dtype == "F16" || dtype == "BF16") return 2;
  return 0;
}

// Reads the whole file; the reader then works on memory whose size it knows.
std::vector<char> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) fail(path, std::string("cannot open for reading (") + std::strerror(errno) + ")");
  const std::streamoff size = in.tellg();
  if (size < 0) fail(path, "cannot determine the file size");
  std::vector<char> bytes(static_cast<size_t>(size));
  in.seekg(0);
  if (size > 0 && !in.read(bytes.data(), size)) fail(path, "read error");
  return bytes;
}

std::uint64_t json_uint(const ojson& v, const std::string& path, const std::string& what) {
  if (!v.is_number_integer() && !v.is_number_unsigned()) fail(path, what + " is not a non-negative integer");
  if (v.is_number_integer() && !v.is_number_unsigned() && v.get<std::int64_t>() < 0)
    fail(path, what + " is negative");
  return v.get<std::uint64_t>();
}

// Makes a rename in path's folder durable (best effort: some file systems refuse to fsync a folder).
void sync_parent_dir(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

const Tensor* SafetensorsFile::find(const std::string& name) const {
  for (const auto& [n, t] : tensors)
    if (n == name) return &t;
  return nullptr;
}

const Tensor& SafetensorsFile::at(const std::string& name) const {
  if (const Tensor* t = find(name)) return *t;
  throw std::runtime_error(path + ": no tensor named '" + shown(name) + "'");
}

// ---- writing ------------------------------------------------------------------------------------

void save_safetensors(const std::string& path, const std::vector<std::pair<std::string, Tensor>>& tensors,
                      const std::map<std::string, std::string>& metadata) {
  ojson header = ojson::object();
  if (!metadata.empty()) {
    ojson meta = ojson::object();
    for (const auto& [k, v] : metadata) meta[k] = v;
    header["__metadata__"] = meta;
  }
  std::set<std::string> seen;
  std::uint64_t offset = 0;
  for (const auto& [name, t] : tensors) {
    if (name.empty() || name == "__metadata__") fail(path, "invalid tensor name '" + name + "'");
    if (!seen.insert(name).second) fail(path, "duplicate tensor name '" + name + "'");
    if (!t.defined()) fail(path, "tensor '" + name + "' is undefined");
    const std::uint64_t bytes = static_cast<std::uint64_t>(t.numel()) * 4;
    header[name] = {{"dtype", "F32"}, {"shape", t.shape().vec()}, {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
  }
  std::string hjson = header.dump();
  while ((hjson.size() + 8) % 8 != 0) hjson.push_back(' ');  // data starts 8-byte aligned, as the reference does

  // Temp file in the destination's directory, so the final rename is atomic on the same filesystem.
  std::string tmpl = path + ".tmp.XXXXXX";
  const int fd = mkstemp(tmpl.data());
  if (fd < 0) fail(path, std::string("cannot create a temporary file beside it (") + std::strerror(errno) + ")");
  {
    // mkstemp creates 0600; give the file the usual 0666 & ~umask like any other output.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ::fchmod(fd, 0666 & ~mask);
  }
  FILE* f = fdopen(fd, "wb");
  if (!f) {
    ::close(fd);
    std::remove(tmpl.c_str());
    fail(path, "cannot open the temporary file");
  }
  bool ok = true;
  auto put = [&](const void* p, size_t n) {
    if (ok && n > 0 && std::fwrite(p, 1, n, f) != n) ok = false;
  };
  unsigned char len_le[8];
  const std::uint64_t hlen = hjson.size();
  for (int i = 0; i < 8; ++i) len_le[i] = static_cast<unsigned char>(hlen >> (8 * i));
  put(len_le, 8);
  put(hjson.data(), hjson.size());
  std::vector<float> chunk;
  for (const auto& [name, t] : tensors) {
    const index_t n = t.numel();
    if constexpr (std::is_same_v<real, float>) {
      put(t.data(), static_cast<size_t>(n) * 4);
    } else {
      chunk.resize(static_cast<size_t>(n));
      for (index_t i = 0; i < n; ++i) chunk[static_cast<size_t>(i)] = static_cast<float>(t.data()[i]);
      put(chunk.data(), chunk.size() * 4);
    }
  }
  // Flushed to the disk before the rename: after a crash or power loss the target holds either the
  // old file or the whole new one (training checkpoints rely on it).
  if (ok && (std::fflush(f) != 0 || ::fsync(::fileno(f)) != 0)) ok = false;
  if (std::fclose(f) != 0) ok = false;
  if (!ok) {
    std::remove(tmpl.c_str());
    fail(path, std::string("write error (") + std::strerror(errno) + ")");
  }
  if (std::rename(tmpl.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmpl.c_str());
    fail(path, "cannot rename the temporary file into place (" + why + ")");
  }
  sync_parent_dir(path);
}

// ---- reading ------------------------------------------------------------------------------------

SafetensorsFile load_safetensors(const std::string& path) {
  const std::vector<char> bytes = read_all(path);
  return parse_safetensors(bytes.data(), bytes.size(), path);
}

SafetensorsFile parse_safetensors(const void* file_bytes, size_t size, const std::string& path) {
  const char* bytes = static_cast<const char*>(file_bytes);
  const std::uint64_t fsize = size;
  if (fsize < 8) fail(path, "too short for a safetensors file (" + std::to_string(fsize) + " bytes, need 8 + header)");
  std::uint64_t hlen = 0;
  for (int i = 0; i < 8; ++i) hlen |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  if (hlen == 0) fail(path, "header length is 0");
  if (hlen > kMaxHeaderBytes) fail(path, "header length " + std::to_string(hlen) + " is absurd (limit 100 MiB)");
  if (hlen > fsize - 8)
    fail(path, "header length " + std::to_string(hlen) + " exceeds the file size (" + std::to_string(fsize) +
                   " bytes): truncated or not a safetensors file");
  const char* hbeg = bytes + 8;
  const std::uint64_t data_size = fsize - 8 - hlen;
  const char* data = hbeg + hlen;

  // Parse, rejecting duplicate top-level keys (the JSON library would silently keep one).
  std::set<std::string> keys;
  std::string duplicate;
  ojson::parser_callback_t cb = [&](int depth, ojson::parse_event_t event, ojson& parsed) {
    if (depth == 1 && event == ojson::parse_event_t::key && !keys.insert(parsed.get<std::string>()).second)
      duplicate = parsed.get<std::string>();
    return true;
  };
  ojson header;
  try {
    header = ojson::parse(hbeg, hbeg + hlen, cb);
  } catch (const std::exception& e) {
    fail(path, "header is not valid JSON (" + json_error_text(e) + ")");
  }
  if (!duplicate.empty()) fail(path, "header names '" + shown(duplicate) + "' twice");
  if (!header.is_object()) fail(path, "header is not a JSON object");

  SafetensorsFile out;
  out.path = path;
  struct Entry {
    std::string name, dtype;
    std::vector<index_t> shape;
    std::uint64_t begin, end;
  };
  std::vector<Entry> entries;
  for (auto it = header.begin(); it != header.end(); ++it) {
    const std::string& name = it.key();
    const ojson& v = it.value();
    if (name == "__metadata__") {
      if (!v.is_object()) fail(path, "__metadata__ is not an object");
      for (auto m = v.begin(); m != v.end(); ++m) {
        if (!m.value().is_string()) fail(path, "__metadata__ value '" + shown(m.key()) + "' is not a string");
        out.metadata[m.key()] = m.value().get<std::string>();
      }
      continue;
    }
    const std::string where = "tensor '" + shown(name) + "'";
    if (!v.is_object()) fail(path, where + ": entry is not an object");
    if (!v.contains("dtype") || !v["dtype"].is_string()) fail(path, where + ": missing or non-string dtype");
    if (!v.contains("shape") || !v["shape"].is_array()) fail(path, where + ": missing or non-array shape");
    if (!v.contains("data_offsets") || !v["data_offsets"].is_array() || v["data_offsets"].size() != 2)
      fail(path, where + ": data_offsets must be an array [begin, end]");
    Entry e;
    e.name = name;
    e.dtype = v["dtype"].get<std::string>();
    const int esize = dtype_size(e.dtype);
    if (esize == 0) fail(path, where + ": unsupported dtype '" + shown(e.dtype) + "' (F32, F64, F16, BF16 are read)");
    const ojson& shape = v["shape"];
    if (shape.size() > 4) fail(path, where + ": " + std::to_string(shape.size()) + " dims (at most 4 are supported)");
    std::uint64_t numel = 1;
    for (size_t i = 0; i < shape.size(); ++i) {
      const std::uint64_t d = json_uint(shape[i], path, where + ": shape[" + std::to_string(i) + "]");
      if (d > static_cast<std::uint64_t>(std::numeric_limits<index_t>::max()))
        fail(path, where + ": shape[" + std::to_string(i) + "] is too large");
      if (d != 0 && numel > (std::numeric_limits<std::uint64_t>::max() / 8) / d)
        fail(path, where + ": shape " + shape.dump() + " overflows");
      numel *= d;
      e.shape.push_back(static_cast<index_t>(d));
    }
    e.begin = json_uint(v["data_offsets"][0], path, where + ": data_offsets[0]");
    e.end = json_uint(v["data_offsets"][1], path, where + ": data_offsets[1]");
    if (e.begin > e.end) fail(path, where + ": data_offsets begin > end");
    if (e.end > data_size)
      fail(path, where + ": data_offsets [" + std::to_string(e.begin) + ", " + std::to_string(e.end) +
                     "] run past the data (" + std::to_string(data_size) + " bytes): truncated file?");
    if (e.end - e.begin != numel * static_cast<std::uint64_t>(esize))
      fail(path, where + ": data_offsets span " + std::to_string(e.end - e.begin) + " bytes but shape " +
                     shape.dump() + " of " + e.dtype + " needs " + std::to_string(numel * esize));
    entries.push_back(std::move(e));
  }
  // The data must be tiled exactly: no gaps, no overlaps, nothing left over.
  std::vector<const Entry*> order;
  for (const auto& e : entries) order.push_back(&e);
  std::stable_sort(order.begin(), order.end(), [](const Entry* a, const Entry* b) {
    return a->begin != b->begin ? a->begin < b->begin : a->end < b->end;
  });
  std::uint64_t pos = 0;
  for (const Entry* e : order) {
    if (e->begin != pos)
      fail(path, "tensor '" + shown(e->name) + "': data_offsets begin at " + std::to_string(e->begin) + ", expected " +
                     std::to_string(pos) + " (gap or overlap)");
    pos = e->end;
  }
  if (pos != data_size)
    fail(path, "data section is " + std::to_string(data_size) + " bytes but the tensors cover " + std::to_string(pos) +
                   " (trailing bytes or truncated header)");

  for (const Entry* e : order) {
    Tensor t = Tensor::empty(Shape::of(e->shape));
    const index_t n = t.numel();
    const char* src = data + e->begin;
    real* dst = t.data();
    if (e->dtype == "F32") {
      for (index_t i = 0; i < n; ++i) {
        float f;
        std::memcpy(&f, src + 4 * i, 4);
        dst[i] = static_cast<real>(f);
      }
    } else if (e->dtype == "F64") {
      for (index_t i = 0; i < n; ++i) {
        double d;
        std::memcpy(&d, src + 8 * i, 8);
        dst[i] = static_cast<real>(d);
      }
    } else {
      const bool bf = e->dtype == "BF16";
      for (index_t i = 0; i < n; ++i) {
        std::uint16_t h;
        std::memcpy(&h, src + 2 * i, 2);
        dst[i] = static_cast<real>(bf ? bf16_to_float(h) : half_to_float(h));
      }
    }
    t.set_name(e->name);
    out.tensors.emplace_back(e->name, std::move(t));
  }
  return out;
}

}  // namespace choreo
