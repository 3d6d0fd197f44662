// JSON field readers (see json_fields.h).
#include "core/json_fields.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace choreo {
namespace {

// What a value is, in words, for "is a string, not an integer".
std::string kind(const nlohmann::json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number_integer()) return "an integer";
  if (v.is_number()) return "a number with a fraction";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  return "an object";
}

// A short rendering of a value for a message (long strings and containers are cut).
std::string shown(const nlohmann::json& v) {
  std::string s = v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

std::string num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

}  // namespace

std::string json_error_words(const std::exception& e) {
  std::string w = e.what();
  if (dynamic_cast<const nlohmann::json::exception*>(&e) && w.rfind("[json.exception.", 0) == 0) {
    const size_t close = w.find("] ");
    if (close != std::string::npos) w = w.substr(close + 2);
  }
  // One line, at most 200 characters: a parse error quotes the input it stopped at.
  for (char& c : w)
    if (c == '\n' || c == '\r') c = ' ';
  if (w.size() > 200) w = w.substr(0, 200) + "...";
  return w;
}

const nlohmann::json& json_field(const nlohmann::json& obj, const std::string& key) {
  if (!obj.is_object()) throw std::invalid_argument("expected an object with '" + key + "', found " + kind(obj));
  auto it = obj.find(key);
  if (it == obj.end()) throw std::invalid_argument(key + " is missing");
  return *it;
}

long long json_int_value(const nlohmann::json& v, const std::string& what, long long lo, long long hi) {
  const std::string range = " (expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ")";
  if (v.is_number_float()) {  // a whole number written as 4.0 is accepted when in range
    const double d = v.get<double>();
    if (d == std::floor(d) && d >= static_cast<double>(lo) && d <= static_cast<double>(hi) && std::fabs(d) < 9.0e18)
      return static_cast<long long>(d);
  }
  if (!v.is_number_integer()) throw std::invalid_argument(what + " is " + kind(v) + " (" + shown(v) + ")" + range);
  if (v.is_number_unsigned()) {
    const unsigned long long u = v.get<unsigned long long>();
    // nlohmann stores every non-negative integer as unsigned: check both ends here too.
    if (hi < 0 || u > static_cast<unsigned long long>(hi) || (lo > 0 && u < static_cast<unsigned long long>(lo))) throw std::invalid_argument(what + " is " + shown(v) + ", out of range" + range);
    return static_cast<long long>(u);
  }
  const long long x = v.get<long long>();
  if (x < lo || x > hi) throw std::invalid_argument(what + " is " + shown(v) + ", out of range" + range);
  return x;
}

std::string json_string_value(const nlohmann::json& v, const std::string& what) {
  if (!v.is_string()) throw std::invalid_argument(what + " is " + kind(v) + " (" + shown(v) + "), not a string");
  return v.get<std::string>();
}

long long json_int(const nlohmann::json& obj, const std::string& key, long long lo, long long hi) {
  return json_int_value(json_field(obj, key), key, lo, hi);
}

double json_number(const nlohmann::json& obj, const std::string& key, double lo, double hi) {
  const nlohmann::json& v = json_field(obj, key);
  if (!v.is_number()) throw std::invalid_argument(key + " is " + kind(v) + " (" + shown(v) + "), not a number");
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi)
    throw std::invalid_argument(key + " is " + shown(v) + ", out of range (expected " + num(lo) + ".." + num(hi) + ")");
  return x;
}

std::vector<int> json_int_list(const nlohmann::json& obj, const std::string& key, int lo, int hi) {
  const nlohmann::json& v = json_field(obj, key);
  if (!v.is_array()) throw std::invalid_argument(key + " is " + kind(v) + " (" + shown(v) + "), not an array of integers");
  std::vector<int> out;
  for (size_t i = 0; i < v.size(); ++i) out.push_back(static_cast<int>(json_int_value(v[i], key + "[" + std::to_string(i) + "]", lo, hi)));
  return out;
}

nlohmann::json json_parse_object(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument("not valid JSON (" + json_error_words(e) + ")");
  }
  if (!j.is_object()) throw std::invalid_argument("is " + kind(j) + ", not an object");
  return j;
}

std::string json_string(const nlohmann::json& obj, const std::string& key) { return json_string_value(json_field(obj, key), key); }

}  // namespace choreo
