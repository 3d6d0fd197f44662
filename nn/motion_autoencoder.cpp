// MotionAutoencoder: see motion_autoencoder.h.
#include "nn/motion_autoencoder.h"

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace choreo::nn {

void MotionAutoencoderOptions::validate() const {
  if (frames <= 0 || channels <= 0 || hidden <= 0 || code <= 0)
    throw std::invalid_argument("MotionAutoencoderOptions: frames, channels, hidden and code must be positive");
}

std::string MotionAutoencoderOptions::to_json() const {
  return nlohmann::json{{"frames", frames}, {"channels", channels}, {"hidden", hidden}, {"code", code}}.dump();
}

MotionAutoencoderOptions MotionAutoencoderOptions::from_json(const std::string& s) {
  MotionAutoencoderOptions o;
  try {
    const nlohmann::json j = nlohmann::json::parse(s);
    o.frames = j.at("frames");
    o.channels = j.at("channels");
    o.hidden = j.at("hidden");
    o.code = j.at("code");
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("MotionAutoencoderOptions: bad config JSON (") + e.what() + ")");
  }
  o.validate();
  return o;
}

MotionAutoencoder::MotionAutoencoder(MotionAutoencoderOptions o, Generator& gen)
    : Module("MotionAutoencoder"), options(std::move(o)) {
  options.validate();
  const index_t in = options.inputs(), h = options.hidden, c = options.code;
  enc = register_module("enc", std::make_shared<Sequential>(std::initializer_list<std::shared_ptr<Module>>{
                                   std::make_shared<Linear>(LinearOptions(in, h), gen), std::make_shared<ReLU>(),
                                   std::make_shared<Linear>(LinearOptions(h, c), gen)}));
  dec = register_module("dec", std::make_shared<Sequential>(std::initializer_list<std::shared_ptr<Module>>{
                                   std::make_shared<Linear>(LinearOptions(c, h), gen), std::make_shared<ReLU>(),
                                   std::make_shared<Linear>(LinearOptions(h, in), gen)}));
}

Tensor MotionAutoencoder::encode(const Tensor& x) {
  if (x.dim() != 2 || x.size(1) != options.inputs())
    throw std::invalid_argument("MotionAutoencoder: input must be [N, " + std::to_string(options.inputs()) + "], got " +
                                x.shape().str());
  return enc->forward(x);
}

Tensor MotionAutoencoder::forward(const Tensor& x) { return dec->forward(encode(x)); }

}  // namespace choreo::nn
