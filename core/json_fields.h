// Reading JSON that people or other tools wrote: typed fields with plausible ranges, and the JSON
// library's own exceptions put into words. The field readers throw std::invalid_argument with a
// message that starts with the field's name ("start_pos is -100000, below 0"); the caller adds the
// file and where in it ("C.json: DANCE_C_1/start_pos is ...").
#pragma once
#include <exception>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace choreo {

// The message of an exception from nlohmann::json without its "[json.exception.type_error.302] "
// prefix ("type must be number, but is string", "parse error at line 1, column 5: ..."); any other
// exception's what() unchanged; on one line, at most 200 characters.
std::string json_error_words(const std::exception& e);

// obj[key]; throws "<key> is missing" (or "... is not an object" when obj is not one).
const nlohmann::json& json_field(const nlohmann::json& obj, const std::string& key);
// An integer in [lo, hi] (a whole number written as 4.0 is accepted); a fraction, a string, a huge or out-of-range value is refused before any
// conversion (the library's own conversion of an out-of-range number is undefined).
long long json_int(const nlohmann::json& obj, const std::string& key, long long lo, long long hi);
// A finite number in [lo, hi].
double json_number(const nlohmann::json& obj, const std::string& key, double lo, double hi);
// A string (of any content: the caller checks what it names).
std::string json_string(const nlohmann::json& obj, const std::string& key);
// An array of integers, each in [lo, hi] (named "<key>[i]" in a message).
std::vector<int> json_int_list(const nlohmann::json& obj, const std::string& key, int lo, int hi);
// A JSON object parsed from `text`; throws "not valid JSON (<words>)" or "... not an object".
nlohmann::json json_parse_object(const std::string& text);
// The same checks on a value that is not a field (an array element): `what` names it.
long long json_int_value(const nlohmann::json& v, const std::string& what, long long lo, long long hi);
std::string json_string_value(const nlohmann::json& v, const std::string& what);

}  // namespace choreo
