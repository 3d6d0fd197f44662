// Reading JSON input without trusting it: the text of a JSON library exception as it goes into our
// one-line error messages, and integer fields checked before they are converted (nlohmann/json
// converts a number to int with a plain cast, undefined behaviour for 1e20).
#pragma once
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/json_fields.h"

namespace choreo {

// The description without nlohmann/json's "[json.exception.<kind>.<id>] " tag, on one line, at
// most 200 characters (a parse error quotes the input it stopped at): json_fields.h's
// json_error_words, under the name the fuzz-hardened readers use.
inline std::string json_error_text(const std::exception& e) { return json_error_words(e); }

// `v` as an integer in [lo, hi] (a whole number written as 4.0 is accepted); anything else throws
// std::invalid_argument("'<what>' is <v>, not an integer in [lo, hi]"). Json is any nlohmann
// json type. (json_fields.h's json_int_value is the stricter reading that refuses 4.0; this one
// is named json_integer so that the two never meet in one overload set.)
template <class Json>
long long json_integer(const Json& v, const std::string& what, long long lo, long long hi) {
  bool ok = false;
  long long x = 0;
  if (v.is_number_unsigned()) {
    const unsigned long long u = v.template get<unsigned long long>();
    ok = u <= static_cast<unsigned long long>(hi) && (lo <= 0 || u >= static_cast<unsigned long long>(lo));
    x = ok ? static_cast<long long>(u) : 0;
  } else if (v.is_number_integer()) {
    x = v.template get<long long>();
    ok = x >= lo && x <= hi;
  } else if (v.is_number_float()) {
    const double d = v.template get<double>();
    ok = d == std::floor(d) && std::fabs(d) < 9.0e18 && d >= static_cast<double>(lo) && d <= static_cast<double>(hi);
    x = ok ? static_cast<long long>(d) : 0;
  }
  if (!ok) {
    std::string shown = v.dump();
    if (shown.size() > 40) shown = shown.substr(0, 40) + "...";
    throw std::invalid_argument("'" + what + "' is " + shown + ", not an integer in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "]");
  }
  return x;
}

// An array of such integers.
template <class Json>
std::vector<int> json_integers(const Json& v, const std::string& what, int lo, int hi) {
  if (!v.is_array()) throw std::invalid_argument("'" + what + "' is not an array");
  std::vector<int> out;
  for (const auto& e : v) out.push_back(static_cast<int>(json_integer(e, what + "[" + std::to_string(out.size()) + "]", lo, hi)));
  return out;
}

}  // namespace choreo
