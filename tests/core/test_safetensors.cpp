// safetensors: round trips, the other float dtypes, and every way a file can be broken — each must
// give a one-line "<path>: <problem>" error, never a crash or an out-of-bounds read (ASan checks).
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/safetensors.h"
#include "tests/support/shared_data.h"

using namespace choreo;
namespace fs = std::filesystem;

namespace {

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void spit(const std::string& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}
// A file from a raw header string and data bytes.
std::string make_file(const std::string& header, const std::string& data, std::uint64_t hlen_override = 0) {
  std::uint64_t n = hlen_override ? hlen_override : header.size();
  std::string out(8, '\0');
  for (int i = 0; i < 8; ++i) out[static_cast<size_t>(i)] = static_cast<char>((n >> (8 * i)) & 0xFF);
  return out + header + data;
}
std::string floats(const std::vector<float>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * 4);
}

// Loading must throw std::runtime_error whose message starts with the path and contains `needle`.
void expect_error(const std::string& path, const std::string& needle) {
  try {
    load_safetensors(path);
    FAIL("loaded a broken file; expected an error containing '" << needle << "'");
  } catch (const std::runtime_error& e) {
    std::string msg = e.what();
    INFO(msg);
    CHECK(msg.rfind(path + ": ", 0) == 0);
    CHECK(msg.find(needle) != std::string::npos);
    CHECK(msg.find('\n') == std::string::npos);
    CHECK(msg.find("[json.exception") == std::string::npos);  // our words, not the JSON library's tag
  }
}

}  // namespace

TEST_CASE("safetensors: round trip keeps names, order, shapes, values and metadata", "[safetensors]") {
  std::string dir = test::make_temp_dir("st");
  std::string p = dir + "/a.safetensors";
  Tensor a = Tensor::from({2, 3}, {1, -2, 3.5f, 4, 5, 6});
  Tensor s = Tensor::scalar(7.25f);
  Tensor e = Tensor::zeros({0, 5});
  Tensor d = Tensor::from({1, 2, 1, 2}, {0.1f, 0.2f, 0.3f, 0.4f});
  save_safetensors(p, {{"z.weight", a}, {"scalar", s}, {"empty", e}, {"a.four_d", d}}, {{"step", "12"}, {"cfg", "{\"x\":1}"}});
  SafetensorsFile f = load_safetensors(p);
  REQUIRE(f.tensors.size() == 4);
  CHECK(f.tensors[0].first == "z.weight");
  CHECK(f.tensors[1].first == "scalar");
  CHECK(f.tensors[2].first == "empty");
  CHECK(f.tensors[3].first == "a.four_d");
  CHECK(f.at("z.weight").shape() == a.shape());
  CHECK(f.at("z.weight").to_vector() == a.to_vector());
  CHECK(f.at("scalar").dim() == 0);
  CHECK(f.at("scalar").item() == 7.25f);
  CHECK(f.at("empty").shape() == Shape({0, 5}));
  CHECK(f.at("a.four_d").to_vector() == d.to_vector());
  CHECK(f.metadata.at("step") == "12");
  CHECK(f.metadata.at("cfg") == "{\"x\":1}");
  CHECK(f.find("nope") == nullptr);
  CHECK_THROWS_WITH(f.at("nope"), Catch::Contains(p) && Catch::Contains("nope"));
  // The header is padded so the data starts 8-byte aligned, and the length field says so.
  std::string raw = slurp(p);
  std::uint64_t hlen = 0;
  for (int i = 0; i < 8; ++i) hlen |= static_cast<std::uint64_t>(static_cast<unsigned char>(raw[static_cast<size_t>(i)])) << (8 * i);
  CHECK(hlen % 8 == 0);
  CHECK(raw.size() == 8 + hlen + 4 * (6 + 1 + 0 + 4));
  // No temporary file left behind.
  int files = 0;
  for (auto& entry : fs::directory_iterator(dir)) files += entry.is_regular_file();
  CHECK(files == 1);
  fs::remove_all(dir);
}

TEST_CASE("safetensors: reads F64, F16 and BF16 and converts them", "[safetensors]") {
  std::string dir = test::make_temp_dir("st");
  std::string p = dir + "/d.safetensors";
  std::vector<double> dv = {1.5, -2.25};
  // F16: 1.0 = 0x3C00, -2.0 = 0xC000, smallest subnormal 2^-24 = 0x0001, 65504 = 0x7BFF.
  std::vector<std::uint16_t> hv = {0x3C00, 0xC000, 0x0001, 0x7BFF};
  // BF16: 1.0 = 0x3F80, -3.0 = 0xC040.
  std::vector<std::uint16_t> bv = {0x3F80, 0xC040};
  std::string data(reinterpret_cast<const char*>(dv.data()), 16);
  data += std::string(reinterpret_cast<const char*>(hv.data()), 8);
  data += std::string(reinterpret_cast<const char*>(bv.data()), 4);
  std::string header =
      R"({"d":{"dtype":"F64","shape":[2],"data_offsets":[0,16]},"h":{"dtype":"F16","shape":[2,2],"data_offsets":[16,24]},)"
      R"("b":{"dtype":"BF16","shape":[2],"data_offsets":[24,28]},"__metadata__":{"k":"v"}})";
  spit(p, make_file(header, data));
  SafetensorsFile f = load_safetensors(p);
  CHECK(f.at("d").to_vector() == std::vector<real>{1.5, -2.25});
  auto h = f.at("h").to_vector();
  CHECK(h[0] == 1.0f);
  CHECK(h[1] == -2.0f);
  CHECK(h[2] == Approx(5.960464477539063e-08));
  CHECK(h[3] == 65504.0f);
  CHECK(f.at("b").to_vector() == std::vector<real>{1.0, -3.0});
  CHECK(f.metadata.at("k") == "v");
  fs::remove_all(dir);
}

TEST_CASE("safetensors: a file truncated at every length is rejected cleanly", "[safetensors]") {
  std::string dir = test::make_temp_dir("st");
  std::string p = dir + "/full.safetensors";
  save_safetensors(p, {{"w", Tensor::from({3, 2}, {1, 2, 3, 4, 5, 6})}, {"b", Tensor::from({2}, {7, 8})}}, {{"m", "x"}});
  std::string raw = slurp(p);
  std::string q = dir + "/cut.safetensors";
  for (size_t len = 0; len < raw.size(); ++len) {
    spit(q, raw.substr(0, len));
    INFO("truncated to " << len << " of " << raw.size() << " bytes");
    CHECK_THROWS_AS(load_safetensors(q), std::runtime_error);
  }
  // Trailing garbage is also refused: the tensors must tile the data exactly.
  spit(q, raw + "xx");
  expect_error(q, "trailing");
  fs::remove_all(dir);
}

TEST_CASE("safetensors: corrupt headers give one-line errors naming the problem", "[safetensors]") {
  std::string dir = test::make_temp_dir("st");
  std::string p = dir + "/bad.safetensors";
  const std::string data8 = floats({1, 2});

  spit(p, "");
  expect_error(p, "too short");
  spit(p, make_file("{}", "", 1ull << 40));
  expect_error(p, "absurd");
  spit(p, make_file("{}", "", 5000));
  expect_error(p, "exceeds the file size");
  spit(p, make_file("", "", 0));
  expect_error(p, "header length is 0");
  spit(p, make_file("this is not json", ""));
  expect_error(p, "not valid JSON");
  spit(p, make_file("[1,2]", ""));
  expect_error(p, "not a JSON object");
  spit(p, make_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", data8));
  expect_error(p, "twice");
  spit(p, make_file(R"({"a":{"dtype":"I64","shape":[1],"data_offsets":[0,8]}})", data8));
  expect_error(p, "unsupported dtype");
  // A name or dtype with a line break in it is shown escaped: the message stays one line.
  spit(p, make_file(R"({"a\nb":{"dtype":"I\n64","shape":[1],"data_offsets":[0,8]}})", data8));
  expect_error(p, "tensor 'a\\nb': unsupported dtype 'I\\n64'");
  spit(p, make_file(R"({"a":{"shape":[2],"data_offsets":[0,8]}})", data8));
  expect_error(p, "dtype");
  spit(p, make_file(R"({"a":{"dtype":"F32","shape":"2","data_offsets":[0,8]}})", data8));
  expect_error(p, "shape");
  spit(p, make_file(R"({"a":{"dtype":"F32","shape":[-2],"data_offsets":[0,8]}})", data8));
  expect_error(p, "negative");
  spit(p, make_file(R"({"a":{"dtype":"F32","shape":[2.5],"data_offsets":[0,8]}})", data8));
  expect_error(p, "shape[0]");
  spit(p, make_file(R"({"a":{"dtype":"F32","shape":[1,1,1,1,2],"data_offsets":[0,8]}})", data8));
  expect_error(p, "at most 4");
  spit(p, make_file(R"({"a":{"dtype":"F32","shape":[4294967296,4294967296,4],"data_offsets":[0,8]}})", data8));
  expect_error(p, "overflows");
  spit(p, make_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0]}})", data8));
  expect_error(p, "data_offsets");
  spit(p, make_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[8,0]}})", data8));
  expect_error(p, "begin > end");
  spit(p, make_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,16]}})", data8));
  expect_error(p, "run past the data");
  spit(p, make_file(R"({"a":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})", data8));
  expect_error(p, "needs 12");
  spit(p, make_file(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},"b":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", data8));
  expect_error(p, "gap or overlap");
  spit(p, make_file(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", data8));
  expect_error(p, "gap or overlap");
  spit(p, make_file(R"({"__metadata__":{"k":3}})", ""));
  expect_error(p, "not a string");
  spit(p, make_file(R"({"a":[1,2]})", ""));
  expect_error(p, "not an object");
  expect_error(dir + "/missing.safetensors", "cannot open");
  fs::remove_all(dir);
}

TEST_CASE("safetensors: flipping any header byte never crashes", "[safetensors]") {
  std::string dir = test::make_temp_dir("st");
  std::string p = dir + "/ok.safetensors";
  save_safetensors(p, {{"w", Tensor::from({2, 2}, {1, 2, 3, 4})}, {"b", Tensor::from({3}, {5, 6, 7})}});
  std::string raw = slurp(p);
  std::string q = dir + "/flip.safetensors";
  int rejected = 0;
  for (size_t i = 0; i < raw.size() - 28; ++i) {
    for (unsigned char x : {0x01, 0x20, 0x80, 0xFF}) {
      std::string b = raw;
      b[i] = static_cast<char>(static_cast<unsigned char>(b[i]) ^ x);
      spit(q, b);
      try {
        SafetensorsFile f = load_safetensors(q);
        for (auto& [n, t] : f.tensors) CHECK(t.numel() >= 0);
      } catch (const std::runtime_error& e) {
        ++rejected;
        CHECK(std::string(e.what()).rfind(q + ": ", 0) == 0);
      }
    }
  }
  CHECK(rejected > 0);
  fs::remove_all(dir);
}

TEST_CASE("safetensors: a failed write leaves no partial output and keeps the old file", "[safetensors]") {
  std::string dir = test::make_temp_dir("st");
  std::string p = dir + "/keep.safetensors";
  save_safetensors(p, {{"w", Tensor::from({2}, {1, 2})}});
  std::string before = slurp(p);
  CHECK_THROWS_WITH(save_safetensors(p, {{"w", Tensor::from({1}, {1})}, {"w", Tensor::from({1}, {2})}}),
                    Catch::Contains(p) && Catch::Contains("duplicate"));
  CHECK_THROWS_WITH(save_safetensors(p, {{"__metadata__", Tensor::from({1}, {1})}}), Catch::Contains("invalid tensor name"));
  CHECK(slurp(p) == before);
  std::string nodir = dir + "/no/such/dir/x.safetensors";
  CHECK_THROWS_WITH(save_safetensors(nodir, {{"w", Tensor::from({1}, {1})}}), Catch::StartsWith(nodir + ": "));
  CHECK_FALSE(fs::exists(nodir));
  int files = 0;
  for (auto& entry : fs::directory_iterator(dir)) files += entry.is_regular_file();
  CHECK(files == 1);
  fs::remove_all(dir);
}
