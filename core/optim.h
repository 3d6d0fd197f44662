// Optimizers (SGD, Adam, RMSprop), ReduceLROnPlateau and gradient-norm clipping, with PyTorch 1.13
// semantics and defaults, so a trajectory can be compared step by step with torch.optim (the golden
// tests do). Every update is elementwise: each element is owned by one thread, so the result is
// bit-identical at any thread count. State (moment buffers, step counts, hyper-parameters) can be
// exported to named tensors + a JSON string for checkpoints and imported back, validated.
#pragma once
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/safetensors.h"
#include "core/tensor.h"

namespace choreo {

using NamedTensors = std::vector<std::pair<std::string, Tensor>>;

class Optimizer {
 public:
  // Parameters with their names (the names key the exported state, like a module's state dict).
  explicit Optimizer(NamedTensors params, double lr);
  // Unnamed parameters are named "0", "1", … in order (as torch's optimizer state_dict does).
  Optimizer(const std::vector<Tensor>& params, double lr);
  virtual ~Optimizer() = default;

  // One update from the current gradients. A parameter without a gradient buffer is skipped (as
  // torch skips grad=None), and its per-parameter step count does not advance.
  virtual void step() = 0;
  void zero_grad();  // zero-fills gradient buffers (keeps the memory, like set_to_none=False)

  double lr() const { return lr_; }
  void set_lr(double lr) { lr_ = lr; }
  const NamedTensors& params() const { return params_; }
  virtual const char* kind() const = 0;  // "SGD", "Adam", "RMSprop"

  // Checkpoint state: buffers go to `tensors` as "<prefix><param>.<buffer>"; the rest (kind,
  // hyper-parameters, step counts, which buffers exist) is returned as a JSON string.
  std::string export_state(const std::string& prefix, NamedTensors& tensors) const;
  // Restores what export_state wrote (hyper-parameters too, as torch's load_state_dict does).
  // Throws "<file path>: optimizer state: <problem>" on a different kind, missing or extra
  // parameters, or a missing / wrongly shaped buffer.
  void import_state(const std::string& prefix, const SafetensorsFile& file, const std::string& json);

 protected:
  struct ParamState {
    long step = 0;
    std::vector<std::pair<std::string, Tensor>> buffers;  // created lazily, zero-filled
  };
  // The buffer `name` of parameter i, created (zeros, same shape as the parameter) on first use.
  Tensor& buffer(size_t i, const char* name, bool* created = nullptr);
  bool has_buffer(size_t i, const char* name) const;
  virtual std::string hyper_json() const = 0;  // {"momentum":…, …} without lr
  virtual void set_hyper_json(const std::string& json) = 0;

  NamedTensors params_;
  std::vector<ParamState> state_;
  double lr_;
};

struct SGDOptions {
  double lr = 1e-3;  // torch has no default; choreo picks 1e-3
  double momentum = 0, dampening = 0, weight_decay = 0;
  bool nesterov = false, maximize = false;
};
class SGD : public Optimizer {
 public:
  SGD(NamedTensors params, SGDOptions o = {});
  SGD(const std::vector<Tensor>& params, SGDOptions o = {});
  void step() override;
  const char* kind() const override { return "SGD"; }
  SGDOptions options;

 private:
  void validate() const;
  std::string hyper_json() const override;
  void set_hyper_json(const std::string& json) override;
};

struct AdamOptions {
  double lr = 1e-3, beta1 = 0.9, beta2 = 0.999, eps = 1e-8, weight_decay = 0;
  bool amsgrad = false, maximize = false;
};
class Adam : public Optimizer {
 public:
  Adam(NamedTensors params, AdamOptions o = {});
  Adam(const std::vector<Tensor>& params, AdamOptions o = {});
  void step() override;
  const char* kind() const override { return "Adam"; }
  AdamOptions options;

 private:
  void validate() const;
  std::string hyper_json() const override;
  void set_hyper_json(const std::string& json) override;
};

struct RMSpropOptions {
  double lr = 1e-2, alpha = 0.99, eps = 1e-8, weight_decay = 0, momentum = 0;
  bool centered = false, maximize = false;
};
class RMSprop : public Optimizer {
 public:
  RMSprop(NamedTensors params, RMSpropOptions o = {});
  RMSprop(const std::vector<Tensor>& params, RMSpropOptions o = {});
  void step() override;
  const char* kind() const override { return "RMSprop"; }
  RMSpropOptions options;

 private:
  void validate() const;
  std::string hyper_json() const override;
  void set_hyper_json(const std::string& json) override;
};

// torch.optim.lr_scheduler.ReduceLROnPlateau: after more than `patience` epochs without an
// improvement (relative or absolute `threshold`), lr ← max(lr·factor, min_lr), then `cooldown` epochs
// during which bad epochs are not counted. A reduction smaller than eps is ignored.
struct ReduceLROnPlateauOptions {
  enum class Mode { Min, Max };
  enum class ThresholdMode { Rel, Abs };
  Mode mode = Mode::Min;
  double factor = 0.1;
  int patience = 10;
  double threshold = 1e-4;
  ThresholdMode threshold_mode = ThresholdMode::Rel;
  int cooldown = 0;
  double min_lr = 0;
  double eps = 1e-8;
};
class ReduceLROnPlateau {
 public:
  ReduceLROnPlateau(Optimizer& opt, ReduceLROnPlateauOptions o = {});
  // Feeds one epoch's metric; returns true if the learning rate was reduced.
  bool step(double metric);
  double best() const { return best_; }
  int num_bad_epochs() const { return num_bad_epochs_; }
  int cooldown_counter() const { return cooldown_counter_; }
  long last_epoch() const { return last_epoch_; }
  std::string export_state() const;  // JSON
  void import_state(const std::string& json, const std::string& where);  // throws "<where>: …"
  ReduceLROnPlateauOptions options;

 private:
  bool is_better(double a, double best) const;
  Optimizer& opt_;
  double best_;
  int num_bad_epochs_ = 0, cooldown_counter_ = 0;
  long last_epoch_ = 0;
};

// torch.nn.utils.clip_grad_norm_ (L2): total = ‖all gradients‖₂; if max_norm/(total+1e-6) < 1 every
// gradient is scaled by it. Returns total. The sum runs over fixed-size blocks combined in a fixed
// order, so the result does not depend on the thread count. Parameters without gradients are skipped.
double clip_grad_norm(const std::vector<Tensor>& params, double max_norm);
double clip_grad_norm(const NamedTensors& params, double max_norm);

}  // namespace choreo
