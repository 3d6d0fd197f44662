// Layer modules: parameter shapes, PyTorch default init, and forward through the ops.
#include "nn/layers.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "nn/init.h"

namespace choreo::nn {

namespace {
void require_positive(index_t v, const char* what, const char* type) {
  if (v <= 0) throw std::invalid_argument(std::string(type) + ": " + what + " must be positive, got " + std::to_string(v));
}
// Bias bound from the weight's fan_in, as torch's reset_parameters does.
void init_bias(Tensor& bias, const Tensor& weight, Generator& gen) {
  if (!bias.defined()) return;
  const index_t f = init::fan_in(weight.shape());
  init::uniform(bias, f > 0 ? 1.0 / std::sqrt(static_cast<double>(f)) : 0.0, gen);
}
}  // namespace

// ---- Linear -------------------------------------------------------------------------------------

Linear::Linear(LinearOptions o, Generator& gen) : Module("Linear"), options(o) {
  require_positive(o.in_features(), "in_features", "Linear");
  require_positive(o.out_features(), "out_features", "Linear");
  weight = register_parameter("weight", Tensor::empty({o.out_features(), o.in_features()}));
  if (o.bias()) bias = register_parameter("bias", Tensor::empty({o.out_features()}));
  reset_parameters(gen);
}
void Linear::reset_parameters(Generator& gen) {
  init::kaiming_uniform_a_sqrt5(weight, gen);
  init_bias(bias, weight, gen);
}
Tensor Linear::forward(const Tensor& x) { return linear(x, weight, bias); }
std::string Linear::describe() const {
  std::ostringstream os;
  os << "Linear(" << options.in_features() << ", " << options.out_features() << (options.bias() ? "" : ", bias=false") << ")";
  return os.str();
}

// ---- Conv1d -------------------------------------------------------------------------------------

Conv1d::Conv1d(Conv1dOptions o, Generator& gen) : Module("Conv1d"), options(o) {
  require_positive(o.in_channels(), "in_channels", "Conv1d");
  require_positive(o.out_channels(), "out_channels", "Conv1d");
  require_positive(o.kernel_size(), "kernel_size", "Conv1d");
  require_positive(o.stride(), "stride", "Conv1d");
  require_positive(o.dilation(), "dilation", "Conv1d");
  if (o.padding() < 0) throw std::invalid_argument("Conv1d: negative padding");
  weight = register_parameter("weight", Tensor::empty({o.out_channels(), o.in_channels(), o.kernel_size()}));
  if (o.bias()) bias = register_parameter("bias", Tensor::empty({o.out_channels()}));
  reset_parameters(gen);
}
void Conv1d::reset_parameters(Generator& gen) {
  init::kaiming_uniform_a_sqrt5(weight, gen);
  init_bias(bias, weight, gen);
}
namespace {
Conv1dArgs conv_args(const Conv1dOptions& o, bool relu) {
  Conv1dArgs a;
  a.stride = o.stride();
  a.padding = o.padding();
  a.dilation = o.dilation();
  a.relu = relu;
  return a;
}
Conv2dArgs conv_args(const Conv2dOptions& o, bool relu) {
  Conv2dArgs a;
  a.stride = o.stride();
  a.padding = o.padding();
  a.relu = relu;
  return a;
}
}  // namespace

Tensor Conv1d::forward(const Tensor& x) { return conv1d(x, weight, bias, conv_args(options, false)); }
Tensor Conv1d::forward_relu(const Tensor& x) { return conv1d(x, weight, bias, conv_args(options, true)); }
std::string Conv1d::describe() const {
  std::ostringstream os;
  os << "Conv1d(" << options.in_channels() << ", " << options.out_channels() << ", k=" << options.kernel_size()
     << ", s=" << options.stride() << ", p=" << options.padding();
  if (options.dilation() != 1) os << ", d=" << options.dilation();
  os << ")";
  return os.str();
}

// ---- Conv2d -------------------------------------------------------------------------------------

Conv2d::Conv2d(Conv2dOptions o, Generator& gen) : Module("Conv2d"), options(o) {
  require_positive(o.in_channels(), "in_channels", "Conv2d");
  require_positive(o.out_channels(), "out_channels", "Conv2d");
  require_positive(o.kernel_size(), "kernel_size", "Conv2d");
  require_positive(o.stride(), "stride", "Conv2d");
  if (o.padding() < 0) throw std::invalid_argument("Conv2d: negative padding");
  const index_t k = o.kernel_size();
  weight = register_parameter("weight", Tensor::empty({o.out_channels(), o.in_channels(), k, k}));
  if (o.bias()) bias = register_parameter("bias", Tensor::empty({o.out_channels()}));
  reset_parameters(gen);
}
void Conv2d::reset_parameters(Generator& gen) {
  init::kaiming_uniform_a_sqrt5(weight, gen);
  init_bias(bias, weight, gen);
}
Tensor Conv2d::forward(const Tensor& x) { return conv2d(x, weight, bias, conv_args(options, false)); }
Tensor Conv2d::forward_relu(const Tensor& x) { return conv2d(x, weight, bias, conv_args(options, true)); }
std::string Conv2d::describe() const {
  std::ostringstream os;
  os << "Conv2d(" << options.in_channels() << ", " << options.out_channels() << ", k=" << options.kernel_size()
     << ", s=" << options.stride() << ", p=" << options.padding() << ")";
  return os.str();
}

// ---- ConvTranspose2d ----------------------------------------------------------------------------

ConvTranspose2d::ConvTranspose2d(ConvTranspose2dOptions o, Generator& gen) : Module("ConvTranspose2d"), options(o) {
  require_positive(o.in_channels(), "in_channels", "ConvTranspose2d");
  require_positive(o.out_channels(), "out_channels", "ConvTranspose2d");
  require_positive(o.kernel_size(), "kernel_size", "ConvTranspose2d");
  require_positive(o.stride(), "stride", "ConvTranspose2d");
  if (o.padding() < 0) throw std::invalid_argument("ConvTranspose2d: negative padding");
  const index_t k = o.kernel_size();
  weight = register_parameter("weight", Tensor::empty({o.in_channels(), o.out_channels(), k, k}));
  if (o.bias()) bias = register_parameter("bias", Tensor::empty({o.out_channels()}));
  reset_parameters(gen);
}
void ConvTranspose2d::reset_parameters(Generator& gen) {
  // fan_in from weight dim 1 (= Co·k·k for the [Ci, Co, k, k] layout): PyTorch's rule, kept on purpose.
  init::kaiming_uniform_a_sqrt5(weight, gen);
  init_bias(bias, weight, gen);
}
Tensor ConvTranspose2d::forward(const Tensor& x) {
  Conv2dArgs a;
  a.stride = options.stride();
  a.padding = options.padding();
  return conv_transpose2d(x, weight, bias, a);
}
std::string ConvTranspose2d::describe() const {
  std::ostringstream os;
  os << "ConvTranspose2d(" << options.in_channels() << ", " << options.out_channels() << ", k=" << options.kernel_size()
     << ", s=" << options.stride() << ")";
  return os.str();
}

// ---- MaxPool2d ----------------------------------------------------------------------------------

MaxPool2d::MaxPool2d(MaxPool2dOptions o) : Module("MaxPool2d"), options(o) {
  require_positive(o.kernel_size(), "kernel_size", "MaxPool2d");
  if (o.stride() < 0) throw std::invalid_argument("MaxPool2d: negative stride");
}
Tensor MaxPool2d::forward(const Tensor& x) { return max_pool2d(x, options.kernel_size(), options.stride()); }
std::string MaxPool2d::describe() const { return "MaxPool2d(" + std::to_string(options.kernel_size()) + ")"; }

// ---- Embedding ----------------------------------------------------------------------------------

Embedding::Embedding(EmbeddingOptions o, Generator& gen) : Module("Embedding"), options(o) {
  require_positive(o.num_embeddings(), "num_embeddings", "Embedding");
  require_positive(o.embedding_dim(), "embedding_dim", "Embedding");
  weight = register_parameter("weight", Tensor::empty({o.num_embeddings(), o.embedding_dim()}));
  reset_parameters(gen);
}
void Embedding::reset_parameters(Generator& gen) { init::normal(weight, 0.0, 1.0, gen); }
Tensor Embedding::forward(IdSpan ids, const Shape& idx_shape) {
  return embedding(weight, ids, idx_shape);
}
std::string Embedding::describe() const {
  return "Embedding(" + std::to_string(options.num_embeddings()) + ", " + std::to_string(options.embedding_dim()) + ")";
}

// ---- containers ---------------------------------------------------------------------------------

Sequential::Sequential(std::initializer_list<std::shared_ptr<Module>> mods) : Module("Sequential") {
  for (auto& m : mods) push_back(m);
}
Sequential& Sequential::push_back(std::shared_ptr<Module> m) {
  add_child(std::to_string(named_children().size()), std::move(m));
  return *this;
}
Tensor Sequential::forward(const Tensor& x) {
  const auto& kids = named_children();
  Tensor h = x;
  for (size_t i = 0; i < kids.size(); ++i) {
    Module* m = kids[i].second.get();
    const bool relu_next = i + 1 < kids.size() && dynamic_cast<ReLU*>(kids[i + 1].second.get()) != nullptr;
    if (relu_next) {  // Conv → ReLU: the fused op, and skip the ReLU
      if (auto* c1 = dynamic_cast<Conv1d*>(m)) {
        h = c1->forward_relu(h);
        ++i;
        continue;
      }
      if (auto* c2 = dynamic_cast<Conv2d*>(m)) {
        h = c2->forward_relu(h);
        ++i;
        continue;
      }
    }
    h = m->forward(h);
  }
  return h;
}

ModuleList& ModuleList::push_back(std::shared_ptr<Module> m) {
  add_child(std::to_string(named_children().size()), std::move(m));
  return *this;
}

}  // namespace choreo::nn
