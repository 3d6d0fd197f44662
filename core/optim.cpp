// Optimizer updates, the plateau scheduler and gradient clipping; formulas follow torch 1.13's
// single-tensor code paths (torch/optim/{sgd,adam,rmsprop}.py) operation by operation.
#include "core/optim.h"

#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/json_fields.h"
#include "core/ops_util.h"
#include "core/json_read.h"

namespace choreo {

using json = nlohmann::json;

namespace {

// Elementwise loops split statically by element: every element is written by exactly one thread.
constexpr index_t kParallelMin = 1 << 15;

void check_positive_or_zero(double v, const char* what, const char* kind) {
  if (!(v >= 0) || !std::isfinite(v))
    throw std::invalid_argument(std::string(kind) + ": invalid " + what + " " + std::to_string(v));
}

NamedTensors name_by_index(const std::vector<Tensor>& params) {
  NamedTensors out;
  for (size_t i = 0; i < params.size(); ++i) out.emplace_back(std::to_string(i), params[i]);
  return out;
}

// Restores an optimizer's hyper-parameters from the JSON its hyper_json() wrote: `read` copies the
// saved fields into a copy of the options, and the copy is kept only if `validate` (the optimizer's
// own check, which reads `options`) accepts it. A state file with an invalid value thus leaves the
// optimizer as it was, and the error names the value.
template <class Options, class Read, class Validate>
void restore_hyper(Options& options, const std::string& text, Read read, Validate validate) {
  const json j = json::parse(text);
  Options o = options;
  read(j, o);
  std::swap(options, o);
  try {
    validate();
  } catch (...) {
    std::swap(options, o);
    throw;
  }
}

}  // namespace

// ---- Optimizer base -----------------------------------------------------------------------------

Optimizer::Optimizer(NamedTensors params, double lr) : params_(std::move(params)), state_(params_.size()), lr_(lr) {
  for (const auto& [name, t] : params_)
    if (!t.defined()) throw std::invalid_argument("optimizer: parameter '" + name + "' is undefined");
}
Optimizer::Optimizer(const std::vector<Tensor>& params, double lr) : Optimizer(name_by_index(params), lr) {}

void Optimizer::zero_grad() {
  for (auto& [name, t] : params_) t.zero_grad();
}

Tensor& Optimizer::buffer(size_t i, const char* name, bool* created) {
  for (auto& [n, t] : state_[i].buffers)
    if (n == name) {
      if (created) *created = false;
      return t;
    }
  state_[i].buffers.emplace_back(name, Tensor::zeros(params_[i].second.shape()));
  if (created) *created = true;
  return state_[i].buffers.back().second;
}

bool Optimizer::has_buffer(size_t i, const char* name) const {
  for (const auto& [n, t] : state_[i].buffers)
    if (n == name) return true;
  return false;
}

std::string Optimizer::export_state(const std::string& prefix, NamedTensors& tensors) const {
  json j;
  j["kind"] = kind();
  j["lr"] = lr_;
  j["hyper"] = json::parse(hyper_json());
  json per = json::array();
  for (size_t i = 0; i < params_.size(); ++i) {
    json b = json::array();
    for (const auto& [n, t] : state_[i].buffers) {
      b.push_back(n);
      tensors.emplace_back(prefix + params_[i].first + "." + n, t);
    }
    per.push_back({{"param", params_[i].first}, {"step", state_[i].step}, {"buffers", b}});
  }
  j["state"] = per;
  return j.dump();
}

void Optimizer::import_state(const std::string& prefix, const SafetensorsFile& file, const std::string& text) {
  auto fail = [&](const std::string& problem) {
    throw std::runtime_error(file.path + ": optimizer state: " + problem);
  };
  json j;
  try {
    j = json::parse(text);
  } catch (const std::exception& e) {
    fail("not valid JSON (" + json_error_words(e) + ")");
  }
  try {
    if (j.at("kind").get<std::string>() != kind())
      fail("saved for " + j.at("kind").get<std::string>() + ", loading into " + kind());
    const json& per = j.at("state");
    if (per.size() != params_.size())
      fail(std::to_string(per.size()) + " parameters saved, optimizer has " + std::to_string(params_.size()));
    std::vector<ParamState> fresh(params_.size());
    for (size_t i = 0; i < params_.size(); ++i) {
      const std::string saved = per[i].at("param").get<std::string>();
      if (saved != params_[i].first)
        fail("parameter " + std::to_string(i) + " is '" + saved + "' in the file but '" + params_[i].first + "' here");
      fresh[i].step = static_cast<long>(json_integer(per[i].at("step"), "step", -(1ll << 62), 1ll << 62));
      if (fresh[i].step < 0) fail("negative step for '" + saved + "'");
      for (const auto& bn : per[i].at("buffers")) {
        const std::string key = prefix + saved + "." + bn.get<std::string>();
        const Tensor* t = file.find(key);
        if (!t) fail("missing tensor '" + key + "'");
        if (t->shape() != params_[i].second.shape())
          fail("tensor '" + key + "' has shape " + t->shape().str() + ", parameter has " +
               params_[i].second.shape().str());
        Tensor copy = t->detach();
        fresh[i].buffers.emplace_back(bn.get<std::string>(), copy);
      }
    }
    const double lr = j.at("lr").get<double>();
    set_hyper_json(j.at("hyper").dump());
    lr_ = lr;
    state_ = std::move(fresh);
  } catch (const json::exception& e) {
    fail("malformed (" + json_error_words(e) + ")");
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
}

// ---- SGD ----------------------------------------------------------------------------------------

SGD::SGD(NamedTensors params, SGDOptions o) : Optimizer(std::move(params), o.lr), options(o) { validate(); }
SGD::SGD(const std::vector<Tensor>& params, SGDOptions o) : Optimizer(params, o.lr), options(o) { validate(); }

void SGD::validate() const {
  check_positive_or_zero(options.lr, "lr", "SGD");
  check_positive_or_zero(options.momentum, "momentum", "SGD");
  check_positive_or_zero(options.weight_decay, "weight_decay", "SGD");
  if (options.nesterov && (options.momentum <= 0 || options.dampening != 0))
    throw std::invalid_argument("SGD: nesterov momentum requires a momentum and zero dampening");
}

void SGD::step() {
  const real lr = static_cast<real>(lr_), wd = static_cast<real>(options.weight_decay);
  const real mom = static_cast<real>(options.momentum), damp1 = static_cast<real>(1 - options.dampening);
  const bool nesterov = options.nesterov, maximize = options.maximize;
  for (size_t i = 0; i < params_.size(); ++i) {
    Tensor& p = params_[i].second;
    const real* g = p.grad_or_null();
    if (!g) continue;
    ++state_[i].step;
    real* w = p.data();
    const index_t n = p.numel();
    if (mom != 0) {
      bool first = false;
      real* buf = buffer(i, "momentum_buffer", &first).data();
      detail::parallel_for(n > kParallelMin, n, [&](index_t k) {
        real d = maximize ? -g[k] : g[k];
        if (wd != 0) d = d + wd * w[k];
        buf[k] = first ? d : buf[k] * mom + damp1 * d;  // torch: buf = clone(d_p) on the first step
        const real upd = nesterov ? d + mom * buf[k] : buf[k];
        w[k] = w[k] - lr * upd;
      });
    } else {
      detail::parallel_for(n > kParallelMin, n, [&](index_t k) {
        real d = maximize ? -g[k] : g[k];
        if (wd != 0) d = d + wd * w[k];
        w[k] = w[k] - lr * d;
      });
    }
  }
}

std::string SGD::hyper_json() const {
  return json{{"momentum", options.momentum}, {"dampening", options.dampening}, {"weight_decay", options.weight_decay},
              {"nesterov", options.nesterov}, {"maximize", options.maximize}}
      .dump();
}
void SGD::set_hyper_json(const std::string& s) {
  restore_hyper(
      options, s,
      [](const json& j, SGDOptions& o) {
        o.momentum = j.at("momentum");
        o.dampening = j.at("dampening");
        o.weight_decay = j.at("weight_decay");
        o.nesterov = j.at("nesterov");
        o.maximize = j.at("maximize");
      },
      [this] { validate(); });
}

// ---- Adam ---------------------------------------------------------------------------------------

Adam::Adam(NamedTensors params, AdamOptions o) : Optimizer(std::move(params), o.lr), options(o) { validate(); }
Adam::Adam(const std::vector<Tensor>& params, AdamOptions o) : Optimizer(params, o.lr), options(o) { validate(); }

void Adam::validate() const {
  check_positive_or_zero(options.lr, "lr", "Adam");
  check_positive_or_zero(options.eps, "eps", "Adam");
  check_positive_or_zero(options.weight_decay, "weight_decay", "Adam");
  if (!(options.beta1 >= 0 && options.beta1 < 1)) throw std::invalid_argument("Adam: invalid beta1 " + std::to_string(options.beta1));
  if (!(options.beta2 >= 0 && options.beta2 < 1)) throw std::invalid_argument("Adam: invalid beta2 " + std::to_string(options.beta2));
}

void Adam::step() {
  const real b1 = static_cast<real>(options.beta1), b2 = static_cast<real>(options.beta2);
  const real one_b1 = static_cast<real>(1 - options.beta1), one_b2 = static_cast<real>(1 - options.beta2);
  const real wd = static_cast<real>(options.weight_decay), eps = static_cast<real>(options.eps);
  const bool amsgrad = options.amsgrad, maximize = options.maximize;
  for (size_t i = 0; i < params_.size(); ++i) {
    Tensor& p = params_[i].second;
    const real* g = p.grad_or_null();
    if (!g) continue;
    const long step = ++state_[i].step;
    real* w = p.data();
    real* m = buffer(i, "exp_avg").data();
    real* v = buffer(i, "exp_avg_sq").data();
    real* vmax = amsgrad ? buffer(i, "max_exp_avg_sq").data() : nullptr;
    // Bias corrections in double from the per-parameter step, as torch does with Python floats.
    const double bc1 = 1 - std::pow(options.beta1, static_cast<double>(step));
    const double bc2 = 1 - std::pow(options.beta2, static_cast<double>(step));
    const real step_size = static_cast<real>(lr_ / bc1);
    const real bc2_sqrt = static_cast<real>(std::sqrt(bc2));
    const index_t n = p.numel();
    detail::parallel_for(n > kParallelMin, n, [&](index_t k) {
      real d = maximize ? -g[k] : g[k];
      if (wd != 0) d = d + wd * w[k];
      m[k] = m[k] * b1 + one_b1 * d;
      v[k] = v[k] * b2 + one_b2 * (d * d);
      real second = v[k];
      if (vmax) {
        vmax[k] = std::max(vmax[k], v[k]);
        second = vmax[k];
      }
      const real denom = std::sqrt(second) / bc2_sqrt + eps;
      w[k] = w[k] - step_size * (m[k] / denom);
    });
  }
}

std::string Adam::hyper_json() const {
  return json{{"betas", {options.beta1, options.beta2}}, {"eps", options.eps}, {"weight_decay", options.weight_decay},
              {"amsgrad", options.amsgrad}, {"maximize", options.maximize}}
      .dump();
}
void Adam::set_hyper_json(const std::string& s) {
  restore_hyper(
      options, s,
      [](const json& j, AdamOptions& o) {
        o.beta1 = j.at("betas").at(0);
        o.beta2 = j.at("betas").at(1);
        o.eps = j.at("eps");
        o.weight_decay = j.at("weight_decay");
        o.amsgrad = j.at("amsgrad");
        o.maximize = j.at("maximize");
      },
      [this] { validate(); });
}

// ---- RMSprop ------------------------------------------------------------------------------------

RMSprop::RMSprop(NamedTensors params, RMSpropOptions o) : Optimizer(std::move(params), o.lr), options(o) { validate(); }
RMSprop::RMSprop(const std::vector<Tensor>& params, RMSpropOptions o) : Optimizer(params, o.lr), options(o) { validate(); }

void RMSprop::validate() const {
  check_positive_or_zero(options.lr, "lr", "RMSprop");
  check_positive_or_zero(options.eps, "eps", "RMSprop");
  check_positive_or_zero(options.alpha, "alpha", "RMSprop");
  check_positive_or_zero(options.momentum, "momentum", "RMSprop");
  check_positive_or_zero(options.weight_decay, "weight_decay", "RMSprop");
}

void RMSprop::step() {
  const real alpha = static_cast<real>(options.alpha), one_alpha = static_cast<real>(1 - options.alpha);
  const real wd = static_cast<real>(options.weight_decay), eps = static_cast<real>(options.eps);
  const real mom = static_cast<real>(options.momentum), lr = static_cast<real>(lr_);
  const bool centered = options.centered, maximize = options.maximize;
  for (size_t i = 0; i < params_.size(); ++i) {
    Tensor& p = params_[i].second;
    const real* g = p.grad_or_null();
    if (!g) continue;
    ++state_[i].step;
    real* w = p.data();
    real* sq = buffer(i, "square_avg").data();
    real* ga = centered ? buffer(i, "grad_avg").data() : nullptr;
    real* buf = mom > 0 ? buffer(i, "momentum_buffer").data() : nullptr;
    const index_t n = p.numel();
    detail::parallel_for(n > kParallelMin, n, [&](index_t k) {
      real d = maximize ? -g[k] : g[k];
      if (wd != 0) d = d + wd * w[k];
      sq[k] = sq[k] * alpha + one_alpha * (d * d);
      real avg;
      if (ga) {
        ga[k] = ga[k] * alpha + one_alpha * d;
        avg = std::sqrt(sq[k] - ga[k] * ga[k]);
      } else {
        avg = std::sqrt(sq[k]);
      }
      avg = avg + eps;
      if (buf) {
        buf[k] = buf[k] * mom + d / avg;
        w[k] = w[k] - lr * buf[k];
      } else {
        w[k] = w[k] - lr * (d / avg);
      }
    });
  }
}

std::string RMSprop::hyper_json() const {
  return json{{"alpha", options.alpha}, {"eps", options.eps}, {"weight_decay", options.weight_decay},
              {"momentum", options.momentum}, {"centered", options.centered}, {"maximize", options.maximize}}
      .dump();
}
void RMSprop::set_hyper_json(const std::string& s) {
  restore_hyper(
      options, s,
      [](const json& j, RMSpropOptions& o) {
        o.alpha = j.at("alpha");
        o.eps = j.at("eps");
        o.weight_decay = j.at("weight_decay");
        o.momentum = j.at("momentum");
        o.centered = j.at("centered");
        o.maximize = j.at("maximize");
      },
      [this] { validate(); });
}

// ---- ReduceLROnPlateau --------------------------------------------------------------------------

ReduceLROnPlateau::ReduceLROnPlateau(Optimizer& opt, ReduceLROnPlateauOptions o) : options(o), opt_(opt) {
  if (!(o.factor < 1.0) || !(o.factor >= 0)) throw std::invalid_argument("ReduceLROnPlateau: factor should be < 1.0");
  if (o.patience < 0 || o.cooldown < 0) throw std::invalid_argument("ReduceLROnPlateau: negative patience or cooldown");
  best_ = o.mode == ReduceLROnPlateauOptions::Mode::Min ? std::numeric_limits<double>::infinity()
                                                          : -std::numeric_limits<double>::infinity();
}

bool ReduceLROnPlateau::is_better(double a, double best) const {
  using M = ReduceLROnPlateauOptions::Mode;
  using TM = ReduceLROnPlateauOptions::ThresholdMode;
  if (options.mode == M::Min && options.threshold_mode == TM::Rel) return a < best * (1.0 - options.threshold);
  if (options.mode == M::Min) return a < best - options.threshold;
  if (options.threshold_mode == TM::Rel) return a > best * (options.threshold + 1.0);
  return a > best + options.threshold;
}

bool ReduceLROnPlateau::step(double metric) {
  ++last_epoch_;
  if (is_better(metric, best_)) {
    best_ = metric;
    num_bad_epochs_ = 0;
  } else {
    ++num_bad_epochs_;
  }
  if (cooldown_counter_ > 0) {
    --cooldown_counter_;
    num_bad_epochs_ = 0;  // bad epochs during cooldown do not count
  }
  bool reduced = false;
  if (num_bad_epochs_ > options.patience) {
    const double old_lr = opt_.lr();
    const double new_lr = std::max(old_lr * options.factor, options.min_lr);
    if (old_lr - new_lr > options.eps) {
      opt_.set_lr(new_lr);
      reduced = true;
    }
    cooldown_counter_ = options.cooldown;
    num_bad_epochs_ = 0;
  }
  return reduced;
}

std::string ReduceLROnPlateau::export_state() const {
  json j{{"num_bad_epochs", num_bad_epochs_}, {"cooldown_counter", cooldown_counter_}, {"last_epoch", last_epoch_}};
  j["best"] = std::isfinite(best_) ? json(best_) : json(nullptr);  // JSON has no infinity: null = none yet
  return j.dump();
}

void ReduceLROnPlateau::import_state(const std::string& text, const std::string& where) {
  try {
    json j = json::parse(text);
    const long long bad = json_integer(j.at("num_bad_epochs"), "num_bad_epochs", -(1ll << 30), 1ll << 30);
    const long long cool = json_integer(j.at("cooldown_counter"), "cooldown_counter", -(1ll << 30), 1ll << 30);
    const long long last = json_integer(j.at("last_epoch"), "last_epoch", -(1ll << 62), 1ll << 62);
    const double best = j.at("best").is_null()
                            ? (options.mode == ReduceLROnPlateauOptions::Mode::Min ? std::numeric_limits<double>::infinity()
                                                                                    : -std::numeric_limits<double>::infinity())
                            : j.at("best").get<double>();
    if (bad < 0 || cool < 0 || last < 0) throw std::invalid_argument("negative counter");
    num_bad_epochs_ = bad;
    cooldown_counter_ = cool;
    last_epoch_ = last;
    best_ = best;
  } catch (const std::exception& e) {
    throw std::runtime_error(where + ": scheduler state: " + json_error_words(e));
  }
}

// ---- gradient clipping --------------------------------------------------------------------------

namespace {
// Over any list of items that `tensor_of` maps to a parameter, so both overloads share one loop and
// neither builds a temporary list (clipping runs every step).
template <class List, class Get>
double clip_grad_norm_impl(const List& params, double max_norm, Get tensor_of) {
  constexpr index_t kBlock = 1 << 14;
  thread_local std::vector<double> partial;  // reused: keeps its capacity across steps
  double total_sq = 0;
  for (const auto& item : params) {
    const Tensor& p = tensor_of(item);
    const real* g = p.grad_or_null();
    if (!g) continue;
    const index_t n = p.numel();
    const index_t nb = (n + kBlock - 1) / kBlock;
    partial.assign(static_cast<size_t>(nb), 0.0);
    double* part = partial.data();
    detail::parallel_for(nb > 4, nb, [&](index_t b) {
      double s = 0;
      const index_t end = std::min(n, (b + 1) * kBlock);
      for (index_t k = b * kBlock; k < end; ++k) s += static_cast<double>(g[k]) * g[k];
      part[b] = s;
    });
    for (index_t b = 0; b < nb; ++b) total_sq += part[b];  // fixed order
  }
  const double total = std::sqrt(total_sq);
  const double coef = max_norm / (total + 1e-6);
  if (coef < 1.0) {
    const real c = static_cast<real>(coef);
    for (const auto& item : params) {
      const Tensor& p = tensor_of(item);
      if (!p.has_grad()) continue;
      real* g = const_cast<Tensor&>(p).grad();
      const index_t n = p.numel();
      detail::parallel_for(n > kParallelMin, n, [&](index_t k) {
        g[k] *= c;
      });
    }
  }
  return total;
}
}  // namespace

double clip_grad_norm(const std::vector<Tensor>& params, double max_norm) {
  return clip_grad_norm_impl(params, max_norm, [](const Tensor& t) -> const Tensor& { return t; });
}

double clip_grad_norm(const NamedTensors& params, double max_norm) {
  return clip_grad_norm_impl(params, max_norm,
                             [](const std::pair<std::string, Tensor>& nt) -> const Tensor& { return nt.second; });
}

}  // namespace choreo
