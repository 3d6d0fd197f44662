// See mp3_gapless.h. Layout (ISO 11172-3 frame header; the Xing/Info and LAME tags as LAME and
// FFmpeg write them): [ID3v2 tag] frame header (4 bytes) side info (17/32 bytes, or 9/17 for MPEG-2)
// "Xing"|"Info", flags (4), [frames 4][bytes 4][TOC 100][quality 4], then the 9-byte encoder string
// and, 12 bytes after it, encoder delay (12 bits) and padding (12 bits).
#include "audio/mp3_gapless.h"

#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace choreo::audio {

double mp3_plain_decoder_lead(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::vector<unsigned char> b(1 << 16);
  in.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(b.size()));
  b.resize(static_cast<size_t>(in.gcount()));
  size_t p = 0;
  if (b.size() >= 10 && b[0] == 'I' && b[1] == 'D' && b[2] == '3') {
    const size_t id3 = (size_t(b[6] & 0x7F) << 21) | (size_t(b[7] & 0x7F) << 14) | (size_t(b[8] & 0x7F) << 7) | (b[9] & 0x7F);
    p = 10 + id3;
    if (p >= b.size()) {  // a large ID3 tag (cover art): read past it
      in.clear();
      in.seekg(static_cast<std::streamoff>(p));
      b.assign(1 << 16, 0);
      in.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(b.size()));
      b.resize(static_cast<size_t>(in.gcount()));
      p = 0;
    }
  }
  while (p + 4 <= b.size() && !(b[p] == 0xFF && (b[p + 1] & 0xE0) == 0xE0)) ++p;
  if (p + 4 > b.size()) return 0;
  const int version_bits = (b[p + 1] >> 3) & 3;  // 3: MPEG-1, 2: MPEG-2, 0: MPEG-2.5
  const int layer_bits = (b[p + 1] >> 1) & 3;     // 1: layer III
  const int rate_index = (b[p + 2] >> 2) & 3;
  const bool mono = (b[p + 3] >> 6) == 3;
  if (layer_bits != 1 || version_bits == 1 || rate_index == 3) return 0;
  static const int kRates[3] = {44100, 48000, 32000};
  const bool mpeg1 = version_bits == 3;
  const int rate = kRates[rate_index] / (mpeg1 ? 1 : version_bits == 2 ? 2 : 4);
  const int frame_samples = mpeg1 ? 1152 : 576;
  const size_t side = mpeg1 ? (mono ? 17 : 32) : (mono ? 9 : 17);
  size_t x = p + 4 + side;
  if (x + 8 > b.size()) return 0;
  const bool xing = (b[x] == 'X' && b[x + 1] == 'i' && b[x + 2] == 'n' && b[x + 3] == 'g') ||
                    (b[x] == 'I' && b[x + 1] == 'n' && b[x + 2] == 'f' && b[x + 3] == 'o');
  if (!xing) return 0;
  const std::uint32_t flags = (std::uint32_t(b[x + 4]) << 24) | (std::uint32_t(b[x + 5]) << 16) |
                              (std::uint32_t(b[x + 6]) << 8) | b[x + 7];
  size_t tag = x + 8 + ((flags & 1) ? 4 : 0) + ((flags & 2) ? 4 : 0) + ((flags & 4) ? 100 : 0) + ((flags & 8) ? 4 : 0);
  if (tag + 24 > b.size()) return 0;
  const bool gapless_tag = (b[tag] == 'L' && b[tag + 1] == 'A' && b[tag + 2] == 'M' && b[tag + 3] == 'E') ||
                           (b[tag] == 'L' && b[tag + 1] == 'a' && b[tag + 2] == 'v' && b[tag + 3] == 'c');
  if (!gapless_tag) return 0;
  const int delay = (b[tag + 21] << 4) | (b[tag + 22] >> 4);
  return static_cast<double>(frame_samples + delay + 529) / rate;
}

}  // namespace choreo::audio
