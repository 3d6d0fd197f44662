// Writes small synthetic C3D files for tests and fuzz seeds: Intel byte order, float (scale < 0) or
// int16 storage, optional analog samples between points, any processor byte.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace choreo::test {

struct SynthC3d {
  std::vector<std::string> labels;
  int frames = 0;
  float rate = 80;
  float scale = -0.1f;       // < 0: float storage
  int analog_per_frame = 0;  // analog samples written after each frame's points
  int processor = 84;        // 84 Intel, 85 DEC, 86 MIPS
  int first_frame = 1;
  // [frames*labels] x, y, z (mm) and residual (< 0 = unseen)
  std::vector<float> xyz, residual;
};

inline void put16(std::string& b, size_t at, int v) {
  b[at] = static_cast<char>(v & 0xff);
  b[at + 1] = static_cast<char>((v >> 8) & 0xff);
}
inline void putf(std::string& b, size_t at, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  for (int i = 0; i < 4; ++i) b[at + static_cast<size_t>(i)] = static_cast<char>((u >> (8 * i)) & 0xff);
}

inline std::string write_synth_c3d(const SynthC3d& s) {
  const int P = static_cast<int>(s.labels.size());
  // Parameter section (block 2, 4 blocks).
  std::string par(4 * 512, '\0');
  par[0] = 1; par[1] = 0x50; par[2] = 4; par[3] = static_cast<char>(s.processor);
  size_t at = 4;
  auto record = [&](int id, const std::string& name, const std::string& body) {
    par[at] = static_cast<char>(name.size());
    par[at + 1] = static_cast<char>(id);
    std::memcpy(&par[at + 2], name.data(), name.size());
    const size_t link = at + 2 + name.size();
    put16(par, link, static_cast<int>(2 + body.size()));
    std::memcpy(&par[link + 2], body.data(), body.size());
    at = link + 2 + body.size();
  };
  std::string g;  // group: description length 0
  g.push_back('\0');
  record(-1, "POINT", g);
  auto param = [&](const std::string& name, int type, std::vector<int> dims, const std::string& data) {
    std::string b;
    b.push_back(static_cast<char>(type));
    b.push_back(static_cast<char>(dims.size()));
    for (int d : dims) b.push_back(static_cast<char>(d));
    b += data;
    b.push_back('\0');
    record(1, name, b);
  };
  auto i16 = [](int v) { std::string d(2, '\0'); put16(d, 0, v); return d; };
  auto f32 = [](float v) { std::string d(4, '\0'); putf(d, 0, v); return d; };
  param("USED", 2, {}, i16(P));
  param("SCALE", 4, {}, f32(s.scale));
  param("RATE", 4, {}, f32(s.rate));
  param("DATA_START", 2, {}, i16(6));
  param("UNITS", -1, {2}, "mm");
  std::string labels;
  for (const auto& l : s.labels) labels += (l + std::string(8, ' ')).substr(0, 8);
  if (P > 0) param("LABELS", -1, {8, P}, labels);
  par[at] = 0;  // end of records
  par[at + 1] = 0;

  std::string head(512, '\0');
  head[0] = 2; head[1] = 0x50;
  put16(head, 2, P);
  put16(head, 4, s.analog_per_frame);
  put16(head, 6, s.first_frame);
  put16(head, 8, s.first_frame + s.frames - 1);
  putf(head, 12, s.scale);
  put16(head, 16, 6);
  put16(head, 18, s.analog_per_frame);
  putf(head, 20, s.rate);

  const bool fl = s.scale < 0;
  const size_t w = fl ? 4 : 2;
  std::string data(static_cast<size_t>(s.frames) * (static_cast<size_t>(P) * 4 * w + static_cast<size_t>(s.analog_per_frame) * w), '\0');
  size_t d = 0;
  for (int f = 0; f < s.frames; ++f) {
    for (int p = 0; p < P; ++p) {
      const size_t k = static_cast<size_t>(f) * static_cast<size_t>(P) + static_cast<size_t>(p);
      for (int a = 0; a < 3; ++a) {
        const float v = s.xyz[k * 3 + static_cast<size_t>(a)];
        if (fl) putf(data, d, v); else put16(data, d, static_cast<int>(std::lround(v / s.scale)));
        d += w;
      }
      if (fl) putf(data, d, s.residual[k]); else put16(data, d, s.residual[k] < 0 ? -1 : static_cast<int>(s.residual[k]));
      d += w;
    }
    for (int a = 0; a < s.analog_per_frame; ++a) {
      if (fl) putf(data, d, 12345.f); else put16(data, d, 999);
      d += w;
    }
  }
  return head + par + data;
}

}  // namespace choreo::test
