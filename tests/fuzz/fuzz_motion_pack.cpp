// libFuzzer target: the motion pack reader (motion/motion_pack.h) from memory, then every clip
// decoded. The input is the index.json text, a NUL byte, then the bytes of the clip file(s) (every
// clip file the index lists reads as those bytes). So that the fuzzer reaches the clip decoder,
// the placeholders @BYTES@ and @FNV@ in the index become those bytes' size and checksum.
#include <cstdint>
#include <string>

#include "core/io.h"
#include "motion/motion_pack.h"
#include "tests/fuzz/fuzz_check.h"

namespace {
void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string all(reinterpret_cast<const char*>(data), size);
  const size_t cut = all.find('\0');
  std::string index = all.substr(0, cut);
  const std::string clips = cut == std::string::npos ? std::string() : all.substr(cut + 1);
  replace_all(index, "@BYTES@", std::to_string(clips.size()));
  replace_all(index, "@FNV@", choreo::hex64(choreo::fnv1a64(clips)));
  choreo::fuzz::expect_clean_refusal("fuzzpack", data, size, [&] {
    const auto pack = choreo::motion::MotionPack::parse("fuzzpack", index, [&](const std::string&) { return clips; });
    for (const std::string& tag : pack.caus()) {
      pack.clip(tag);
      pack.clip_on_default_skeleton(tag);
    }
  });
  return 0;
}
