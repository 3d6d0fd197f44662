// InpaintNet: frame encoder, the U-Net and frame decoder, built in the reference's registration
// order; the forward follows motion_model.py step by step (transpose, pad, U-Net, crop, transpose).
#include "nn/inpaint_net.h"

#include <array>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/json_fields.h"

namespace choreo::nn {

namespace {


void need(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("InpaintNetOptions: " + what);
}

std::shared_ptr<Sequential> conv1d_stack(int cin, int cout, int hidden, int n, int k, Generator& gen) {
  auto s = std::make_shared<Sequential>();
  for (int i = 0; i < n; ++i) {
    const int a = i == 0 ? cin : hidden, b = i == n - 1 ? cout : hidden;
    s->push_back(std::make_shared<Conv1d>(Conv1dOptions(a, b, k).padding(k / 2), gen));
    if (i < n - 1) s->push_back(std::make_shared<ReLU>());
  }
  return s;
}

std::shared_ptr<Sequential> double_conv(int cin, int cout, Generator& gen) {
  auto s = std::make_shared<Sequential>();
  s->push_back(std::make_shared<Conv2d>(Conv2dOptions(cin, cout, 3).padding(1), gen));
  s->push_back(std::make_shared<ReLU>());
  s->push_back(std::make_shared<Conv2d>(Conv2dOptions(cout, cout, 3).padding(1), gen));
  s->push_back(std::make_shared<ReLU>());
  return s;
}

}  // namespace

std::string InpaintNetOptions::plan_name() const {
  if (unet_channels == std::vector<int>{32, 32, 32, 32} && bottleneck == 32) return "flat32";
  if (unet_channels == std::vector<int>{32, 64, 128, 256} && bottleneck == 256) return "32-64-128-256";
  return "custom";
}

InpaintNetOptions InpaintNetOptions::preset(const std::string& part, const std::string& plan) {
  InpaintNetOptions o;
  if (part == "joint") o.params = 96;
  else if (part == "root") o.params = 7;
  else throw std::invalid_argument("InpaintNet: unknown part '" + part + "' (joint or root)");
  if (plan == "flat32") {
    o.unet_channels = {32, 32, 32, 32};
    o.bottleneck = 32;
  } else if (plan == "32-64-128-256") {
    o.unet_channels = {32, 64, 128, 256};
    o.bottleneck = 256;
  } else {
    throw std::invalid_argument("InpaintNet: unknown U-Net plan '" + plan + "' (flat32 or 32-64-128-256)");
  }
  return o;
}

void InpaintNetOptions::validate() const {
  need(params > 0 && params <= 4096, "params must be in [1, 4096]");
  need(!unet_channels.empty() && unet_channels.size() <= 8, "unet_channels needs 1..8 levels");
  for (int c : unet_channels) need(c > 0 && c <= 4096, "unet_channels entries must be in [1, 4096]");
  need(bottleneck > 0 && bottleneck <= 4096, "bottleneck must be in [1, 4096]");
  const int div = 1 << unet_channels.size();
  need(frames > 0 && frames <= 65536 && frames % div == 0,
       "frames must be a multiple of 2^levels = " + std::to_string(div) + " in [1, 65536]");
  need(feat > 0 && feat_pad >= feat && feat_pad <= 4096 && feat_pad % div == 0,
       "feat_pad must be >= feat, at most 4096 and a multiple of 2^levels = " + std::to_string(div));
  need(hidden > 0 && hidden <= 4096, "hidden must be in [1, 4096]");
  need(frame_layers >= 0 && frame_layers <= 64, "frame_layers must be in [0, 64]");
  need(frame_layers > 0 || feat == params, "without frame layers the U-Net sees the parameters: feat must equal params");
  need(kernel > 0 && kernel % 2 == 1 && kernel <= 63, "kernel must be odd, in [1, 63]");
}

std::int64_t InpaintNetOptions::parameter_count() const {
  validate();
  // The constructors below, layer by layer (every layer has a bias).
  auto conv1d_stack = [&](std::int64_t cin, std::int64_t cout) {
    std::int64_t n = 0;
    for (int i = 0; i < frame_layers; ++i) {
      const std::int64_t a = i == 0 ? cin : hidden, b = i == frame_layers - 1 ? cout : hidden;
      n += a * b * kernel + b;
    }
    return n;
  };
  auto double_conv = [](std::int64_t cin, std::int64_t cout) { return cin * cout * 9 + cout + cout * cout * 9 + cout; };
  std::int64_t n = conv1d_stack(params, feat) + conv1d_stack(feat, params), cin = 1;
  for (int c : unet_channels) {
    n += double_conv(cin, c);
    cin = c;
  }
  n += double_conv(cin, bottleneck);
  cin = bottleneck;
  for (auto it = unet_channels.rbegin(); it != unet_channels.rend(); ++it) {
    n += cin * *it * 4 + *it + double_conv(2 * *it, *it);  // ConvTranspose2d(k = 2), then the double conv
    cin = *it;
  }
  return n + unet_channels.front() + 1;  // head: 1x1 Conv2d to one channel
}

std::string InpaintNetOptions::to_json() const {
  nlohmann::json j{{"params", params},   {"frames", frames},           {"feat", feat},
                   {"feat_pad", feat_pad}, {"hidden", hidden},         {"frame_layers", frame_layers},
                   {"kernel", kernel},   {"unet_channels", unet_channels}, {"bottleneck", bottleneck}};
  return j.dump();
}

InpaintNetOptions InpaintNetOptions::from_json(const std::string& s) {
  InpaintNetOptions o;
  try {
    // Each field read as an integer of at most 2^20 before validate() checks what it means.
    constexpr int kBig = 1 << 20;
    const nlohmann::json j = json_parse_object(s);
    o.params = static_cast<int>(json_int(j, "params", 0, kBig));
    o.frames = static_cast<int>(json_int(j, "frames", 0, kBig));
    o.feat = static_cast<int>(json_int(j, "feat", 0, kBig));
    o.feat_pad = static_cast<int>(json_int(j, "feat_pad", 0, kBig));
    o.hidden = static_cast<int>(json_int(j, "hidden", 0, kBig));
    o.frame_layers = static_cast<int>(json_int(j, "frame_layers", 0, kBig));
    o.kernel = static_cast<int>(json_int(j, "kernel", 0, kBig));
    o.unet_channels = json_int_list(j, "unet_channels", 0, kBig);
    o.bottleneck = static_cast<int>(json_int(j, "bottleneck", 0, kBig));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("inpainting options: ") + e.what());
  }
  o.validate();
  return o;
}

UNet::UNet(const std::vector<int>& chans, int bott, Generator& gen) : Module("UNet") {
  if (chans.empty() || chans.size() > kMaxLevels)
    throw std::invalid_argument("UNet: needs 1.." + std::to_string(kMaxLevels) + " levels, got " +
                                std::to_string(chans.size()));
  downs = register_module("downs", std::make_shared<ModuleList>());
  int cin = 1;
  for (int c : chans) {
    downs->push_back(double_conv(cin, c, gen));
    cin = c;
  }
  pool = register_module("pool", std::make_shared<MaxPool2d>(MaxPool2dOptions(2)));
  bottleneck = register_module("bottleneck", double_conv(cin, bott, gen));
  ups = register_module("ups", std::make_shared<ModuleList>());
  up_convs = register_module("up_convs", std::make_shared<ModuleList>());
  cin = bott;
  for (auto it = chans.rbegin(); it != chans.rend(); ++it) {
    ups->push_back(std::make_shared<ConvTranspose2d>(ConvTranspose2dOptions(cin, *it, 2).stride(2), gen));
    up_convs->push_back(double_conv(2 * *it, *it, gen));
    cin = *it;
  }
  head = register_module("head", std::make_shared<Conv2d>(Conv2dOptions(chans.front(), 1, 1), gen));
}

Tensor UNet::forward(const Tensor& x) {
  std::array<Tensor, kMaxLevels> skips;  // skips[i]: [N, c_i, H/2^i, W/2^i]
  const size_t levels = downs->size();
  Tensor h = x;
  for (size_t i = 0; i < levels; ++i) {
    h = (*downs)[i].forward(h);
    skips[i] = h;
    h = pool->forward(h);
  }
  h = bottleneck->forward(h);
  for (size_t i = 0; i < ups->size(); ++i) {
    Tensor up = (*ups)[i].forward(h);
    h = (*up_convs)[i].forward(concat({up, skips[levels - 1 - i]}, 1));
  }
  return head->forward(h);
}

InpaintNet::InpaintNet(InpaintNetOptions o, Generator& gen) : Module("InpaintNet"), options(std::move(o)) {
  options.validate();
  const auto& op = options;
  if (op.frame_layers > 0)
    frame_enc = register_module("frame_enc", conv1d_stack(op.params, op.feat, op.hidden, op.frame_layers, op.kernel, gen));
  unet = register_module("unet", std::make_shared<UNet>(op.unet_channels, op.bottleneck, gen));
  if (op.frame_layers > 0)
    frame_dec = register_module("frame_dec", conv1d_stack(op.feat, op.params, op.hidden, op.frame_layers, op.kernel, gen));
}

Tensor InpaintNet::forward(const Tensor& x) {
  const auto& op = options;
  if (x.dim() != 3 || x.size(1) != op.frames || x.size(2) != op.params)
    throw std::invalid_argument("InpaintNet: input must be [N, " + std::to_string(op.frames) + ", " +
                                std::to_string(op.params) + "], got " + x.shape().str());
  const index_t N = x.size(0), T = op.frames, F = op.feat;
  const int p = (op.feat_pad - op.feat) / 2;
  if (!frame_enc) {  // the ablation without frame encoder/decoder: the [T, P] map is the image
    Tensor img = pad(reshape(x, {N, 1, T, F}), 3, p, op.feat_pad - op.feat - p);  // [N, 1, T, Fp]
    return reshape(slice(unet->forward(img), 3, p, p + F), {N, T, F});          // [N, T, P]
  }
  Tensor h = frame_enc->forward(transpose(x, 1, 2));             // [N, F, T]
  Tensor img = reshape(transpose(h, 1, 2), {N, 1, T, F});        // [N, 1, T, F]
  img = pad(img, 3, p, op.feat_pad - op.feat - p);               // [N, 1, T, Fp]
  img = slice(unet->forward(img), 3, p, p + F);                  // [N, 1, T, F]
  h = transpose(reshape(img, {N, T, F}), 1, 2);                  // [N, F, T]
  return transpose(frame_dec->forward(h), 1, 2);                 // [N, T, P]
}

}  // namespace choreo::nn
