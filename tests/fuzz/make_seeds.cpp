// Writes tiny synthetic seed files for the fuzzers: fuzz_seeds DIR writes DIR/<target>/ for every
// target, each input made by the project's own writer where there is one, so that the fuzzers
// start from valid structure: C3D files in float and int storage with gaps and analog samples;
// procedural BVH files; safetensors in every dtype; a checkpoint with optimizer and scheduler
// state; tiny stage-1 and stage-2 weights; a one-clip motion pack; choreography JSON, the CSV,
// time files and --cau lists; WAV, FLAC, OGG, AIFF and MP3 audio; a feature cache entry.
#include <sndfile.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "apps/method/song_cache.h"
#include "apps/method/stage1_weights.h"
#include "apps/method/stage2_weights.h"
#include "core/io.h"
#include "core/optim.h"
#include "core/rng.h"
#include "core/safetensors.h"
#include "motion/bvh.h"
#include "motion/kinematic_beats.h"
#include "motion/markers.h"
#include "motion/motion_pack.h"
#include "nn/checkpoint.h"
#include "tests/fuzz/fuzz_models.h"
#include "tests/motion/c3d_synth.h"
#include "tests/motion/procedural.h"

namespace {
using namespace choreo;
namespace fs = std::filesystem;

std::string root;
int seeds = 0;

std::string dir_of(const std::string& target) {
  const std::string d = root + "/" + target;
  fs::create_directories(d);
  return d;
}
void put(const std::string& target, const std::string& name, const std::string& bytes) {
  std::ofstream(dir_of(target) + "/" + name, std::ios::binary) << bytes;
  ++seeds;
}

void c3d_seeds() {
  int n = 0;
  for (float scale : {-0.1f, 0.25f})
    for (int analog : {0, 4})
      for (bool full : {false, true}) {
        test::SynthC3d s;
        if (full) {
          for (const auto& name : motion::marker_names()) s.labels.push_back("s:" + name);
        } else {
          s.labels = {"A", "B", "C"};
        }
        s.frames = full ? 6 : 4;
        s.scale = scale;
        s.analog_per_frame = analog;
        for (int f = 0; f < s.frames; ++f)
          for (size_t p = 0; p < s.labels.size(); ++p) {
            s.xyz.insert(s.xyz.end(), {static_cast<float>(10 * p + f), static_cast<float>(p), 900.0f - static_cast<float>(p)});
            s.residual.push_back((f + static_cast<int>(p)) % 5 == 0 ? -1.0f : 1.0f);
          }
        put("c3d", "seed" + std::to_string(n++) + ".c3d", test::write_synth_c3d(s));
      }
}

void bvh_seeds() {
  const motion::Motion m = test::procedural_dance(3);
  for (const char* order : {"ZXY", "XYZ"}) {
    motion::BvhOptions o;
    o.order = order;
    put("bvh", std::string("dance_") + order + ".bvh", motion::format_bvh(m, o));
  }
  put("bvh", "minimal.bvh",
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.0125\n0 0 0 0 0 0\n1 2 3 10 20 30\n");
}

// Saves through `save(path)` into a scratch file and files its bytes as a seed.
template <class Save>
void put_saved(const std::string& target, const std::string& name, Save save) {
  const std::string tmp = dir_of(target) + "/." + name + ".tmp";
  save(tmp);
  put(target, name, read_file(tmp));
  fs::remove(tmp);
}

// A safetensors file with one tensor of another dtype (the writer stores F32 only).
std::string raw_safetensors(const std::string& dtype, const std::string& data, const std::string& shape) {
  std::string header = "{\"__metadata__\":{\"k\":\"v\"},\"t\":{\"dtype\":\"" + dtype + "\",\"shape\":" + shape +
                       ",\"data_offsets\":[0," + std::to_string(data.size()) + "]}}";
  std::string out(8, '\0');
  for (int i = 0; i < 8; ++i) out[static_cast<size_t>(i)] = static_cast<char>((header.size() >> (8 * i)) & 0xFF);
  return out + header + data;
}

void safetensors_seeds() {
  put_saved("safetensors", "f32.safetensors", [](const std::string& p) {
    save_safetensors(p, {{"a", Tensor::from({2, 3}, {1, 2, 3, 4, 5, 6})}, {"b", Tensor::scalar(7)}, {"c", Tensor::zeros({0, 2})}},
                     {{"format", "seed"}});
  });
  put("safetensors", "f16.safetensors", raw_safetensors("F16", std::string("\x00\x3c\x00\xc0\x01\x00\xff\x7b", 8), "[2,2]"));
  put("safetensors", "bf16.safetensors", raw_safetensors("BF16", std::string("\x80\x3f\x00\xc0", 4), "[2]"));
  put("safetensors", "f64.safetensors", raw_safetensors("F64", std::string("\x00\x00\x00\x00\x00\x00\xf0\x3f", 8), "[1,1,1,1]"));
}

void checkpoint_seeds() {
  put_saved("checkpoint", "adam.ckpt", [](const std::string& p) {
    fuzz::TinyModule m;
    Adam opt(m.named_parameters());
    ReduceLROnPlateau sched(opt);
    nn::CheckpointInfo info;
    info.model_type = m.type();
    info.config_json = "{}";
    info.step = 3;
    info.seed = 42;
    info.extra["note"] = "seed";
    nn::save_checkpoint(p, m, &opt, info, &sched);
  });
  put_saved("checkpoint", "weights_only.ckpt", [](const std::string& p) {
    fuzz::TinyModule m;
    nn::CheckpointInfo info;
    info.config_json = "{}";
    nn::save_checkpoint(p, m, nullptr, info);
  });
}

void stage1_seeds() {
  for (const char* decoder : {"gru", "mlp"}) {
    put_saved("stage1_weights", std::string(decoder) + ".safetensors", [&](const std::string& p) {
      nn::CAUPredictorOptions o;
      o.in_channels = 2;
      o.window = 8;
      o.enc_channels = {2};
      o.kernel = 3;
      o.stride = 2;
      o.m_dim = o.emb_dim = o.hidden = 2;
      o.vocab = 5;
      o.decoder = decoder;
      Generator gen(1);
      nn::CAUPredictor model(o, gen);
      const method::Vocabulary vocab = method::Vocabulary::from_tags({"C-1-1", "C-2-1"});
      method::save_stage1_model(p, model, vocab, {{"C-1-1", 4}, {"C-2-1", 8}});
    });
  }
}

void stage2_seeds() {
  nn::InpaintNetOptions o;
  o.params = 4;
  o.frames = 4;
  o.feat = 2;
  o.feat_pad = 2;
  o.hidden = 2;
  o.frame_layers = 1;
  o.kernel = 1;
  o.unet_channels = {2};
  o.bottleneck = 2;
  Generator gen(2);
  method::InpaintModels models;
  models.joint = std::make_unique<nn::InpaintNet>(o, gen);
  o.params = 7;
  models.root = std::make_unique<nn::InpaintNet>(o, gen);
  const std::string prefix = dir_of("stage2_weights") + "/.pair";
  method::save_inpaint_models(models, prefix, {{"note", "seed"}});
  for (const char* part : {"joint", "root"}) {
    const std::string path = prefix + "_" + part + ".safetensors";
    put("stage2_weights", std::string(part) + ".safetensors", read_file(path));
    fs::remove(path);
  }
}

// The pack the writer makes from one short procedural clip, in the target's format: index.json with
// the clip file's size and checksum as placeholders, a NUL byte, the clip file.
void motion_pack_seeds() {
  motion::CauLibrary lib;
  motion::CauClip c;
  c.tag = "C-1-1";
  c.dance_type = "C";
  c.capture = "synth";
  c.beats = 2;
  c.motion = test::procedural_dance(24);
  c.kinematic_beats = motion::kinematic_beats(c.motion);
  c.beat_anchors = motion::beat_anchors(c.kinematic_beats, c.motion.frames(), c.beats);
  lib.clips.push_back(c);
  lib.skeletons["synth"] = c.motion.skeleton;
  lib.no_motion.push_back({"W-1-1", "capture missing", 2});
  const std::string dir = dir_of("motion_pack") + "/.pack";
  motion::write_motion_pack(lib, dir, "fuzz seed");
  const std::string clips = read_file(dir + "/clips_C.bin");
  std::string index = read_file(dir + "/index.json");
  auto replace = [&](const std::string& from, const std::string& to) {
    const size_t at = index.find(from);
    if (at == std::string::npos) throw std::runtime_error("motion pack seed: '" + from + "' not in the index");
    index.replace(at, from.size(), to);
  };
  replace(std::to_string(clips.size()), "@BYTES@");
  replace(hex64(fnv1a64(clips)), "@FNV@");
  put("motion_pack", "one_clip.pack", index + std::string(1, '\0') + clips);
  fs::remove_all(dir);
}

void text_seeds() {
  put("choreography", "two.json",
      R"([{"name":"DANCE_C_1","dance_type":"C","dance_id":1,"start_pos":10,"end_pos":410,"movements":["START","C-1-1","C-2-1","HOLD"],"durations":[2,4,8,2]},)"
      R"({"name":"DANCE_C_2","dance_type":"C","dance_id":2,"start_pos":0,"end_pos":100,"movements":["C-3-2"],"durations":[4]}])");
  const std::string csv =
      "c3d_file,movement_tag,fake_start_frame,fake_end_frame,start_frame,end_frame,beats\n"
      "C_1,C-1-1,0,100,12,140.5,4\r\nC_1,C-2-1,100,200,141,300,8\n\nT_2,T-0-0,0,10,0,9,\n";
  put("intervals_cau", "dataset.csv", csv);
  put("intervals_corpus", "dataset.csv", csv);
  put("intervals_cau", "reordered.csv", "beats,end_frame,start_frame,movement_tag,c3d_file\n4,20,2,R-1-1,cap\n");
  put("times", "plain.txt", "0.5\n1.0\n1.5\n");
  put("times", "madmom.beats", "# beats\n0.0913\t1\n0.55\t2\n1.01e0\t3\n\n.5e1 4\r\n");
  put("cau_list", "commas.txt", "C-1-1,C-2-1,R-3-2");
  put("cau_list", "lines.txt", "C-1-1\n  T-10-3\r\nW-2-1\t\n");
}

// One second of a chirp through libsndfile in `format`, at `rate` Hz with `channels` channels.
void audio_seed(const std::string& name, int format, int rate, int channels, int frames) {
  const std::string path = dir_of("audio") + "/" + name;
  SF_INFO si{};
  si.samplerate = rate;
  si.channels = channels;
  si.format = format;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &si);
  if (!f) {
    std::cerr << "fuzz_seeds: " << name << " not written (libsndfile: " << sf_strerror(nullptr) << ")\n";
    return;
  }
  std::vector<float> x(static_cast<size_t>(frames * channels));
  for (int i = 0; i < frames; ++i)
    for (int c = 0; c < channels; ++c) x[static_cast<size_t>(i * channels + c)] = 0.5f * std::sin(0.01f * i * i / (c + 1));
  sf_writef_float(f, x.data(), frames);
  sf_close(f);
  ++seeds;
}

void audio_seeds() {
  audio_seed("pcm16.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 8000, 1, 400);
  audio_seed("float_stereo.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 11025, 2, 300);
  audio_seed("pcm24.aiff", SF_FORMAT_AIFF | SF_FORMAT_PCM_24, 8000, 1, 300);
  audio_seed("mono.flac", SF_FORMAT_FLAC | SF_FORMAT_PCM_16, 8000, 1, 600);
  audio_seed("vorbis.ogg", SF_FORMAT_OGG | SF_FORMAT_VORBIS, 8000, 1, 2000);
  audio_seed("layer3.mp3", SF_FORMAT_MPEG | SF_FORMAT_MPEG_LAYER_III, 8000, 1, 2000);
}

void feature_cache_seeds() {
  put_saved("feature_cache", "entry.safetensors", [](const std::string& p) {
    method::SongInput s;
    s.music.frames = 3;
    s.music.channels = 14;
    for (int i = 0; i < 3 * 14; ++i) s.music.x.push_back(0.01f * static_cast<float>(i));
    s.beats = {0.005, 0.015};
    s.tempo = 120;
    s.duration = 0.03;
    method::write_song_cache(p, fuzz::kCacheKey, s);
  });
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_seeds DIR (writes DIR/<target>/ for every fuzz target)\n";
    return 2;
  }
  root = argv[1];
  try {
    c3d_seeds();
    bvh_seeds();
    safetensors_seeds();
    checkpoint_seeds();
    stage1_seeds();
    stage2_seeds();
    motion_pack_seeds();
    text_seeds();
    audio_seeds();
    feature_cache_seeds();
  } catch (const std::exception& e) {
    std::cerr << "fuzz_seeds: " << e.what() << "\n";
    return 1;
  }
  std::cout << "fuzz_seeds: " << seeds << " seeds in " << root << "\n";
  return 0;
}
