// What every fuzz target asserts about a parser's refusal, beside "no crash, hang, leak or
// sanitizer report": it is a std::runtime_error whose message is one line, starts with the name the
// input was given (the file, as the user would see it) and carries no raw JSON-library text. Any
// other exception escapes the target, which libFuzzer reports as a crash.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace choreo::fuzz {

// `input` is what the parser read: text the message merely quotes from it is not held against it.
inline void check_message(const std::string& what, const std::string& name, const std::string& input) {
  const std::string tag = "[json.exception";
  const char* problem = nullptr;
  if (what.compare(0, name.size(), name) != 0) problem = "does not start with the input's name";
  else if (what.find('\n') != std::string::npos) problem = "is not one line";
  else if (what.find(tag) != std::string::npos && input.find(tag) == std::string::npos) problem = "shows the JSON library's own text";
  if (!problem) return;
  std::fprintf(stderr, "fuzz: error message %s (expected '%s: ...'):\n%s\n", problem, name.c_str(), what.c_str());
  std::abort();
}

// Runs `parse` on `data`; a std::runtime_error it throws must pass check_message.
template <class F>
void expect_clean_refusal(const std::string& name, const std::uint8_t* data, size_t size, F&& parse) {
  try {
    parse();
  } catch (const std::runtime_error& e) {
    check_message(e.what(), name, std::string(reinterpret_cast<const char*>(data), size));
  }
}

}  // namespace choreo::fuzz
