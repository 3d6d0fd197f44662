// The layers the two ChoreoNet networks are built from, each a thin Module over one op in
// core/ops.h, with PyTorch's parameter names, layouts and default initialisation (see nn/init.h).
// Options structs follow the PyTorch C++ frontend: `Conv2dOptions(1, 32, 3).padding(1)`; a setter
// returns the options, the same-named getter with no argument reads the value.
//
// Shapes (N batch, C channels, L length, H×W image, T time, I/O features):
//   Linear            x [..., I]        -> [..., O]         weight [O, I], bias [O]
//   Conv1d            x [N, Ci, L]      -> [N, Co, Lout]    weight [Co, Ci, K], bias [Co]
//   Conv2d            x [N, Ci, H, W]   -> [N, Co, H', W']  weight [Co, Ci, K, K], bias [Co]
//   ConvTranspose2d   x [N, Ci, H, W]   -> [N, Co, H', W']  weight [Ci, Co, K, K], bias [Co]
//   MaxPool2d         x [N, C, H, W]    -> [N, C, H/k, W/k]
//   Embedding         ids (shape S)     -> S + [D]          weight [V, D]
#pragma once
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include "core/ops.h"
#include "core/rng.h"
#include "nn/module.h"

#define CHOREO_ARG(T, name)           \
 public:                              \
  auto& name(T v) {                   \
    name##_ = v;                      \
    return *this;                     \
  }                                   \
  T name() const { return name##_; }  \
                                      \
 private:                             \
  T name##_

namespace choreo::nn {

struct LinearOptions {
  LinearOptions(index_t in, index_t out) : in_features_(in), out_features_(out) {}
  CHOREO_ARG(index_t, in_features);
  CHOREO_ARG(index_t, out_features);
  CHOREO_ARG(bool, bias) = true;
};
class Linear : public Module {
 public:
  Linear(LinearOptions o, Generator& gen);
  Tensor forward(const Tensor& x) override;
  std::string describe() const override;
  void reset_parameters(Generator& gen);
  LinearOptions options;
  Tensor weight, bias;  // bias undefined when options.bias() is false
};

struct Conv1dOptions {
  Conv1dOptions(index_t in, index_t out, int kernel) : in_channels_(in), out_channels_(out), kernel_size_(kernel) {}
  CHOREO_ARG(index_t, in_channels);
  CHOREO_ARG(index_t, out_channels);
  CHOREO_ARG(int, kernel_size);
  CHOREO_ARG(int, stride) = 1;
  CHOREO_ARG(int, padding) = 0;
  CHOREO_ARG(int, dilation) = 1;
  CHOREO_ARG(bool, bias) = true;
};
class Conv1d : public Module {
 public:
  Conv1d(Conv1dOptions o, Generator& gen);
  Tensor forward(const Tensor& x) override;
  Tensor forward_relu(const Tensor& x);  // relu(forward(x)) as one fused op (core/ops.h)
  std::string describe() const override;
  void reset_parameters(Generator& gen);
  Conv1dOptions options;
  Tensor weight, bias;
};

struct Conv2dOptions {
  Conv2dOptions(index_t in, index_t out, int kernel) : in_channels_(in), out_channels_(out), kernel_size_(kernel) {}
  CHOREO_ARG(index_t, in_channels);
  CHOREO_ARG(index_t, out_channels);
  CHOREO_ARG(int, kernel_size);  // square kernels only (all the networks use)
  CHOREO_ARG(int, stride) = 1;
  CHOREO_ARG(int, padding) = 0;
  CHOREO_ARG(bool, bias) = true;
};
class Conv2d : public Module {
 public:
  Conv2d(Conv2dOptions o, Generator& gen);
  Tensor forward(const Tensor& x) override;
  Tensor forward_relu(const Tensor& x);  // relu(forward(x)) as one fused op (core/ops.h)
  std::string describe() const override;
  void reset_parameters(Generator& gen);
  Conv2dOptions options;
  Tensor weight, bias;
};

using ConvTranspose2dOptions = Conv2dOptions;
class ConvTranspose2d : public Module {
 public:
  ConvTranspose2d(ConvTranspose2dOptions o, Generator& gen);
  Tensor forward(const Tensor& x) override;
  std::string describe() const override;
  void reset_parameters(Generator& gen);
  ConvTranspose2dOptions options;
  Tensor weight, bias;  // weight [Ci, Co, K, K] (PyTorch's transposed layout)
};

struct MaxPool2dOptions {
  explicit MaxPool2dOptions(int kernel) : kernel_size_(kernel) {}
  CHOREO_ARG(int, kernel_size);
  CHOREO_ARG(int, stride) = 0;  // 0 = kernel_size, like PyTorch's stride=None
};
class MaxPool2d : public Module {
 public:
  explicit MaxPool2d(MaxPool2dOptions o);
  Tensor forward(const Tensor& x) override;
  std::string describe() const override;
  MaxPool2dOptions options;
};

struct EmbeddingOptions {
  EmbeddingOptions(index_t num, index_t dim) : num_embeddings_(num), embedding_dim_(dim) {}
  CHOREO_ARG(index_t, num_embeddings);
  CHOREO_ARG(index_t, embedding_dim);
};
class Embedding : public Module {
 public:
  Embedding(EmbeddingOptions o, Generator& gen);
  // ids of shape idx_shape, each in [0, num_embeddings) -> idx_shape + [D]
  Tensor forward(IdSpan ids, const Shape& idx_shape);
  std::string describe() const override;
  void reset_parameters(Generator& gen);
  EmbeddingOptions options;
  Tensor weight;
};

class ReLU : public Module {
 public:
  ReLU() : Module("ReLU") {}
  Tensor forward(const Tensor& x) override { return relu(x); }
};

// Children named "0", "1", … like torch.nn.Sequential; forward chains them. A Conv1d or Conv2d
// followed by a ReLU runs as the fused conv + ReLU op (same result, one pass less over the
// activations each way); the children and their parameters stay as they are.
class Sequential : public Module {
 public:
  Sequential() : Module("Sequential") {}
  Sequential(std::initializer_list<std::shared_ptr<Module>> mods);
  Sequential& push_back(std::shared_ptr<Module> m);
  Tensor forward(const Tensor& x) override;
  size_t size() const { return named_children().size(); }
  Module& operator[](size_t i) const { return *named_children().at(i).second; }
};

// Children named "0", "1", … like torch.nn.ModuleList; no forward of its own.
class ModuleList : public Module {
 public:
  ModuleList() : Module("ModuleList") {}
  ModuleList& push_back(std::shared_ptr<Module> m);
  size_t size() const { return named_children().size(); }
  Module& operator[](size_t i) const { return *named_children().at(i).second; }
};

}  // namespace choreo::nn
