// Stage 1's pieces on hand-built data: music windows at the song's edges, teacher-forced
// sequences of a small dance, the generation masks, and the stage-1 weights format.
#include <catch2/catch.hpp>

#include <filesystem>
#include <limits>
#include <set>

#include "apps/method/stage1.h"
#include "apps/method/stage1_weights.h"
#include "core/io.h"
#include "core/safetensors.h"
#include "tests/support/shared_data.h"

using namespace choreo;
using namespace choreo::method;

namespace {

// [frames][C] with value 10·t + c, so every read names its frame and channel.
MusicMatrix ramp_music(int frames, int channels) {
  MusicMatrix m;
  m.frames = frames;
  m.channels = channels;
  m.x.resize(static_cast<size_t>(frames * channels));
  for (int t = 0; t < frames; ++t)
    for (int c = 0; c < channels; ++c) m.x[static_cast<size_t>(t * channels + c)] = 10.0f * t + c;
  return m;
}

ExpertDance small_dance() {
  ExpertDance d;
  d.name = "DANCE_C_1";
  d.type = "C";
  d.id = 1;
  d.movements = {"C-1-1", "C-2-1", "START", "C-3-1"};
  d.beats = {4, 2, 2, 4};
  d.start_frame = 25;                      // 1 s at 25 fps
  d.end_frame = 25 + 12 * 25 / 2;          // 12 beats of 0.5 s
  return d;
}

nn::CAUPredictorOptions tiny_options(int vocab) {
  nn::CAUPredictorOptions o;
  o.window = 64;
  o.enc_channels = {4, 4};
  o.m_dim = 8;
  o.emb_dim = 8;
  o.hidden = 8;
  o.vocab = vocab;
  return o;
}

}  // namespace

TEST_CASE("music_window reads the song and zero-pads past both edges", "[method]") {
  const MusicMatrix m = ramp_music(50, 3);
  const int W = 20;
  std::vector<real> win(static_cast<size_t>(3 * W), -1);
  music_window(m, 0.05, W, win.data());  // centre frame 5: frames -5 .. 14
  for (int c = 0; c < 3; ++c)
    for (int w = 0; w < W; ++w) {
      const int t = 5 - W / 2 + w;
      CHECK(win[static_cast<size_t>(c * W + w)] == (t < 0 ? real(0) : real(10 * t + c)));
    }
  music_window(m, 0.45, W, win.data());  // centre frame 45: frames 35 .. 54, the last 5 outside
  for (int w = 0; w < W; ++w) {
    const int t = 45 - W / 2 + w;
    CHECK(win[static_cast<size_t>(2 * W + w)] == (t >= 50 ? real(0) : real(10 * t + 2)));
  }
  music_window(m, -30.0, W, win.data());  // far before the song: silence
  for (real v : win) CHECK(v == 0);
}

TEST_CASE("make_sequences: one teacher-forced step per unit, EOD after the last, overlapping cuts", "[method]") {
  const Vocabulary v = Vocabulary::from_tags({"C-1-1", "C-2-1", "C-3-1"});
  const ExpertDance d = small_dance();
  REQUIRE(d.beat_period_s() == Approx(0.5));
  const MusicMatrix music = ramp_music(1000, 14);
  const int A = v.id_of("C-1-1"), B = v.id_of("C-2-1"), C = v.id_of("C-3-1");

  const auto whole = make_sequences(d, music, v, 100);
  REQUIRE(whole.size() == 1);
  CHECK(whole[0].centers_s == std::vector<double>{1.0, 3.0, 4.0, 5.0, 7.0});  // beats 0, 4, 6, 8, 12
  CHECK(whole[0].y_prev == std::vector<int>{v.sod(), A, B, v.nil(), C});      // START has no clip: NIL
  CHECK(whole[0].target == std::vector<int>{A, B, v.nil(), C, v.eod()});
  CHECK(whole[0].music == &music);
  CHECK(whole[0].dance == "DANCE_C_1");

  // Snapped to tracked beats: a centre moves only to a beat within half a period (0.25 s).
  const std::vector<double> tracked{1.1, 2.9, 4.05, 5.3, 7.4};
  CHECK(make_sequences(d, music, v, 100, &tracked)[0].centers_s == std::vector<double>{1.1, 2.9, 4.05, 5.0, 7.0});

  const auto cut = make_sequences(d, music, v, 4);  // steps [0, 4) and [2, 5): hop = length / 2
  REQUIRE(cut.size() == 2);
  CHECK(cut[0].target == std::vector<int>{A, B, v.nil(), C});
  CHECK(cut[1].target == std::vector<int>{v.nil(), C, v.eod()});
  CHECK(cut[1].y_prev == std::vector<int>{B, v.nil(), C});
  CHECK(cut[1].centers_s == std::vector<double>{4.0, 5.0, 7.0});
}

TEST_CASE("generate_units keeps to the allowed units, the style, the beats and the no-repeat rule", "[method]") {
  std::vector<std::string> tags;
  for (const char* type : {"C", "R"})
    for (int i = 0; i <= 7; ++i) tags.push_back(std::string(type) + "-" + std::to_string(i) + "-1");  // X-0-1: a pose
  const Vocabulary v = Vocabulary::from_tags(tags);
  std::vector<int> unit_beats(static_cast<size_t>(v.size()), 0);
  std::vector<bool> allowed(static_cast<size_t>(v.size()), false);
  for (int t = 0; t < v.sod(); ++t) {
    unit_beats[static_cast<size_t>(t)] = 2 + t % 3;
    allowed[static_cast<size_t>(t)] = t % 8 != 3;  // C-3-1 and R-3-1 have no motion
  }
  Generator gen(7);
  nn::CAUPredictor model(tiny_options(v.size()), gen);
  const MusicMatrix music = ramp_music(3000, 14);
  std::vector<double> beats;
  for (int b = 0; b < 40; ++b) beats.push_back(0.5 + 0.5 * b);

  for (const std::string style : {"C", "R", "auto"})
    for (std::uint64_t seed = 0; seed < 6; ++seed) {
      GenerateOptions o;
      o.style = style;
      o.seed = seed;
      o.temperature = seed == 0 ? 0.0 : 2.0;  // greedy once, then wide sampling
      o.top_k = 8;
      const auto units = generate_units(model, v, music, beats, allowed, unit_beats, o);
      REQUIRE(!units.empty());
      int next_beat = 0;
      for (size_t i = 0; i < units.size(); ++i) {
        const GeneratedUnit& u = units[i];
        INFO("style " << style << " seed " << seed << " unit " << i << " " << u.tag);
        CHECK(allowed[static_cast<size_t>(u.token)]);
        CHECK(u.tag == v.tags[static_cast<size_t>(u.token)]);
        CHECK(u.tag.substr(0, 1) == (style == "auto" ? units[0].tag.substr(0, 1) : style));
        CHECK(u.beats == unit_beats[static_cast<size_t>(u.token)]);
        CHECK(u.first_beat == next_beat);
        CHECK(u.first_beat + u.beats <= static_cast<int>(beats.size()) - 1);
        if (i > 0) CHECK(u.token != units[i - 1].token);
        if (i > 0) CHECK(u.tag.find("-0-") == std::string::npos);  // a pose only opens a dance
        next_beat += u.beats;
      }
      // It stops only when no allowed unit fits what is left (the shortest is 2 beats).
      CHECK(static_cast<int>(beats.size()) - 1 - next_beat < 4);
    }
  GenerateOptions w;
  w.style = "W";  // no waltz units at all
  CHECK_THROWS_WITH(generate_units(model, v, music, beats, allowed, unit_beats, w),
                    Catch::Contains("only 0 moves"));
}

TEST_CASE("stage-1 weights: vocabulary and unit beats travel with the parameters", "[method]") {
  const Vocabulary v = Vocabulary::from_tags({"T-1-1", "T-2-1", "T-3-1"});
  Generator gen(3);
  nn::CAUPredictor model(tiny_options(v.size()), gen);
  const std::string path = (std::filesystem::temp_directory_path() / "choreo_test_stage1.safetensors").string();
  save_stage1_model(path, model, v, {{"T-1-1", 4}, {"T-3-1", 8}}, {{"seed", "3"}});
  Stage1Model back = load_stage1_model(path);
  CHECK(back.vocab.tags == v.tags);
  CHECK(back.unit_beats == std::vector<int>{4, 0, 8, 0, 0, 0});
  CHECK(back.metadata.at("seed") == "3");
  CHECK(back.model->options.to_json() == model.options.to_json());
  const NamedTensors a = model.named_parameters(), b = back.model->named_parameters();
  REQUIRE(a.size() == b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    REQUIRE(a[k].first == b[k].first);
    REQUIRE(a[k].second.numel() == b[k].second.numel());
    for (index_t i = 0; i < a[k].second.numel(); ++i) REQUIRE(a[k].second.data()[i] == b[k].second.data()[i]);
  }
  // Damaged parameters are refused: a NaN by name, a changed value by the checksum.
  const SafetensorsFile pristine = load_safetensors(path);  // its own tensors (copies share storage)
  SafetensorsFile f = load_safetensors(path);
  f.tensors[0].second.data()[0] = std::numeric_limits<real>::quiet_NaN();
  save_safetensors(path, f.tensors, f.metadata);
  CHECK_THROWS_WITH(load_stage1_model(path), Catch::Contains(path) && Catch::Contains(f.tensors[0].first) &&
                                                 Catch::Contains("non-finite"));
  f = load_safetensors(path);
  f.tensors[0].second.data()[0] = pristine.tensors[0].second.data()[0] + real(0.5);
  save_safetensors(path, f.tensors, f.metadata);
  CHECK_THROWS_WITH(load_stage1_model(path), Catch::Contains("checksum"));
  save_safetensors(path, pristine.tensors, pristine.metadata);
  CHECK_NOTHROW(load_stage1_model(path));
  // A file whose metadata disagrees is refused, naming the file.
  f = load_safetensors(path);
  f.metadata["vocabulary"] = "T-1-1,T-2-1,SOD,EOD,NIL";
  save_safetensors(path, f.tensors, f.metadata);
  CHECK_THROWS_WITH(load_stage1_model(path), Catch::Contains(path) && Catch::Contains("does not match"));
  f.metadata["vocabulary"] = "T-1-1,T-2-1,T-3-1";
  save_safetensors(path, f.tensors, f.metadata);
  CHECK_THROWS_WITH(load_stage1_model(path), Catch::Contains("SOD, EOD, NIL"));
  std::filesystem::remove(path);
}

TEST_CASE("train_stage1 resumed from a mid-epoch checkpoint ends bit-identical to the unbroken run", "[method]") {
  const Vocabulary v = Vocabulary::from_tags({"C-1-1", "C-2-1", "C-3-1"});
  const MusicMatrix music = ramp_music(1000, 14);
  std::vector<TrainingSequence> train;
  for (int k = 0; k < 5; ++k) {
    ExpertDance d = small_dance();
    d.start_frame += 5 * k;  // five slightly different dances
    for (auto& s : make_sequences(d, music, v, 3)) train.push_back(s);
  }
  const std::vector<TrainingSequence> val = make_sequences(small_dance(), music, v, 100);
  const std::string dir = choreo::test::make_temp_dir("stage1-resume");
  Stage1TrainOptions opt;
  opt.epochs = 3;
  opt.batch = 2;
  opt.patience = 10;    // keeps the best epoch's tensors in the checkpoint too
  opt.jitter_s = 0.05;  // and draws augmentation from the training stream
  opt.log_path = dir + "/log.jsonl";
  opt.checkpoint.path = dir + "/run.ckpt";
  const int per_epoch = (static_cast<int>(train.size()) + 1) / 2;
  opt.checkpoint.every = per_epoch + 1;  // the trainer leaves the last one (the command removes it), mid-epoch here
  nn::CAUPredictorOptions mo = tiny_options(v.size());
  mo.dropout = 0.2;  // and the model's own dropout stream
  Generator g1(5);
  nn::CAUPredictor whole(mo, g1);
  const Stage1Report a = train_stage1(whole, train, val, opt);
  REQUIRE(a.steps == 3 * per_epoch);
  REQUIRE(a.steps / (per_epoch + 1) * (per_epoch + 1) % per_epoch != 0);  // not at an epoch's end
  const std::string whole_log = read_file(opt.log_path);

  Generator g2(5);
  nn::CAUPredictor resumed(mo, g2);  // freshly initialised: everything must come from the checkpoint
  opt.checkpoint.resume = true;
  const Stage1Report b = train_stage1(resumed, train, val, opt);
  CHECK(b.steps == a.steps);
  CHECK(b.train_nll == a.train_nll);
  CHECK(b.val_nll == a.val_nll);
  CHECK(b.best_epoch == a.best_epoch);
  const auto pa = whole.named_parameters(), pb = resumed.named_parameters();
  for (size_t k = 0; k < pa.size(); ++k)
    CHECK(std::equal(pa[k].second.data(), pa[k].second.data() + pa[k].second.numel(), pb[k].second.data()));
  CHECK(read_file(opt.log_path) == whole_log);

  // Other training data than the checkpointed run's: refused.
  std::vector<TrainingSequence> fewer(train.begin(), train.end() - 1);
  Generator g3(5);
  nn::CAUPredictor other(mo, g3);
  CHECK_THROWS_WITH(train_stage1(other, fewer, val, opt), Catch::Contains("the training data (or their split) differ"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("stage-1 weights: options describing a model the file does not hold are refused before it is built", "[method]") {
  const Vocabulary v = Vocabulary::from_tags({"T-1-1"});
  Generator gen(6);
  nn::CAUPredictor model(tiny_options(v.size()), gen);
  const std::string path = (std::filesystem::temp_directory_path() / "choreo_test_stage1_options.safetensors").string();
  save_stage1_model(path, model, v, {{"T-1-1", 4}});
  SafetensorsFile f = load_safetensors(path);
  std::filesystem::remove(path);
  CHECK_NOTHROW(stage1_model_from(f));
  // A few bytes of metadata asking for a 4096-wide, 4096-channel model (billions of parameters):
  // refused by its parameter count, not by running out of memory.
  nn::CAUPredictorOptions big = model.options;
  big.hidden = big.m_dim = big.emb_dim = 4096;
  big.enc_channels = {4096, 4096};
  f.metadata["options"] = big.to_json();
  CHECK_THROWS_WITH(stage1_model_from(f), Catch::StartsWith(path + ": the 'options' metadata describe a model of ") &&
                                              Catch::Contains("but the file holds"));
  big = model.options;
  big.hidden = 1 << 20;
  f.metadata["options"] = big.to_json();
  CHECK_THROWS_WITH(stage1_model_from(f), Catch::StartsWith(path + ": bad 'options' metadata") && Catch::Contains("hidden"));
}

TEST_CASE("choose_style: the type with the most mass among those the tempo fits, else among all", "[method]") {
  const std::map<std::string, int> moves{{"C", 10}, {"R", 10}, {"T", 10}, {"W", 10}};
  const std::map<std::string, double> mostly_waltz{{"C", 0.3}, {"R", 0.1}, {"T", 0.2}, {"W", 0.4}};
  CHECK(choose_style(mostly_waltz, moves, 128) == "C");  // no rumba or waltz is counted at 128 bpm
  CHECK(choose_style(mostly_waltz, moves, 145) == "T");  // above the cha-cha's 144
  CHECK(choose_style(mostly_waltz, moves, 85) == "W");   // rumba and waltz both fit: the mass decides
  CHECK(choose_style(mostly_waltz, moves, 65) == "R");   // below the waltz's 70
  CHECK(choose_style(mostly_waltz, moves, 100) == "W");  // every range holds 100
  CHECK(choose_style(mostly_waltz, moves, 200) == "W");  // none fits: the mass alone
  CHECK(choose_style(mostly_waltz, moves, 0) == "W");    // no tempo (too few beats)
  // A type that fits the tempo but has too few moves left is not chosen; with no danceable type
  // that fits, the mass decides among the danceable ones.
  const std::map<std::string, int> few_cha_cha{{"C", 4}, {"R", 10}, {"T", 10}, {"W", 10}};
  CHECK(choose_style(mostly_waltz, few_cha_cha, 128) == "T");
  const std::map<std::string, int> no_fast_dance{{"C", 4}, {"R", 10}, {"T", 0}, {"W", 10}};
  CHECK(choose_style(mostly_waltz, no_fast_dance, 128) == "W");
  CHECK(choose_style(mostly_waltz, {{"C", 1}, {"R", 2}}, 128).empty());
}
