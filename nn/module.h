// Module: the base of every layer and network. It owns named parameters and named child modules in
// registration order, so `named_parameters()` yields PyTorch's dotted names ("enc.convs.0.weight")
// in PyTorch's order — which is what makes a state dict written here load into the equivalent
// torch.nn.Module with strict=True, and lets golden values be compared tensor by tensor.
#pragma once
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/optim.h"  // NamedTensors
#include "core/safetensors.h"
#include "core/tensor.h"

namespace choreo::nn {

class Module {
 public:
  explicit Module(std::string type) : type_(std::move(type)) {}
  virtual ~Module() = default;
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;

  // Single-input forward (what Sequential chains). Modules whose forward takes more than one
  // argument (GRU, Embedding, the networks) throw here and offer their own typed forward.
  virtual Tensor forward(const Tensor& x);

  // A short description of this module's own configuration, e.g. "Conv1d(14, 32, k=5, s=2, p=2)".
  virtual std::string describe() const { return type_; }
  const std::string& type() const { return type_; }

  // Parameters and children, in registration order, dotted names from here down.
  NamedTensors named_parameters() const;
  std::vector<Tensor> parameters() const;
  const std::vector<std::pair<std::string, std::shared_ptr<Module>>>& named_children() const { return children_; }
  const NamedTensors& own_parameters() const { return params_; }
  index_t num_parameters() const;

  void train(bool on = true);
  void eval() { train(false); }
  bool is_training() const { return training_; }
  void zero_grad();

  // State dict. `save` writes every parameter (F32) under its dotted name (plus `prefix`).
  NamedTensors state_dict(const std::string& prefix = "") const;
  void save(const std::string& path, const std::map<std::string, std::string>& metadata = {}) const;
  // Copies values from a loaded file: every parameter must be present with the same shape; with
  // strict, a tensor under `prefix` that the model does not have is an error too. All-or-nothing:
  // nothing is copied unless everything checks. Errors: "<path>: <tensor>: <problem>".
  void load_state_dict(const SafetensorsFile& file, const std::string& prefix = "", bool strict = true);
  void load(const std::string& path) { load_state_dict(load_safetensors(path)); }

 protected:
  // Registers a leaf parameter (requires_grad is switched on) and returns the handle.
  Tensor register_parameter(const std::string& name, Tensor t);
  template <class M>
  std::shared_ptr<M> register_module(const std::string& name, std::shared_ptr<M> m) {
    add_child(name, m);
    return m;
  }
  void add_child(const std::string& name, std::shared_ptr<Module> m);

 private:
  void collect(const std::string& prefix, NamedTensors& out) const;
  std::string type_;
  NamedTensors params_;
  std::vector<std::pair<std::string, std::shared_ptr<Module>>> children_;
  bool training_ = true;
};

// One line per module, indented by depth: name, description, own parameter shapes and count.
std::string summary(const Module& m, const std::string& name = "");

}  // namespace choreo::nn
