// Module bookkeeping: registration, dotted names, train/eval, state-dict save and validated load.
#include "nn/module.h"

#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace choreo::nn {

Tensor Module::forward(const Tensor&) {
  throw std::logic_error(type_ + ": has no single-input forward (use its typed forward)");
}

Tensor Module::register_parameter(const std::string& name, Tensor t) {
  if (name.empty() || name.find('.') != std::string::npos)
    throw std::invalid_argument(type_ + ": invalid parameter name '" + name + "'");
  for (const auto& [n, p] : params_)
    if (n == name) throw std::invalid_argument(type_ + ": parameter '" + name + "' registered twice");
  t.set_requires_grad(true);
  t.set_name(name);
  params_.emplace_back(name, t);
  return t;
}

void Module::add_child(const std::string& name, std::shared_ptr<Module> m) {
  if (name.empty() || name.find('.') != std::string::npos)
    throw std::invalid_argument(type_ + ": invalid child name '" + name + "'");
  if (!m) throw std::invalid_argument(type_ + ": child '" + name + "' is null");
  for (const auto& [n, c] : children_)
    if (n == name) throw std::invalid_argument(type_ + ": child '" + name + "' registered twice");
  children_.emplace_back(name, std::move(m));
}

void Module::collect(const std::string& prefix, NamedTensors& out) const {
  for (const auto& [n, p] : params_) out.emplace_back(prefix + n, p);
  for (const auto& [n, c] : children_) c->collect(prefix + n + ".", out);
}

NamedTensors Module::named_parameters() const {
  NamedTensors out;
  collect("", out);
  return out;
}

std::vector<Tensor> Module::parameters() const {
  std::vector<Tensor> out;
  for (auto& [n, p] : named_parameters()) out.push_back(p);
  return out;
}

index_t Module::num_parameters() const {
  index_t n = 0;
  for (auto& [name, p] : named_parameters()) n += p.numel();
  return n;
}

void Module::train(bool on) {
  training_ = on;
  for (auto& [n, c] : children_) c->train(on);
}

void Module::zero_grad() {
  // Walks the tree directly: named_parameters() would build every dotted name (heap) each step.
  for (auto& [n, p] : params_) p.zero_grad();
  for (auto& [n, c] : children_) c->zero_grad();
}

NamedTensors Module::state_dict(const std::string& prefix) const {
  NamedTensors out;
  collect(prefix, out);
  return out;
}

void Module::save(const std::string& path, const std::map<std::string, std::string>& metadata) const {
  save_safetensors(path, state_dict(), metadata);
}

void Module::load_state_dict(const SafetensorsFile& file, const std::string& prefix, bool strict) {
  const NamedTensors mine = named_parameters();
  std::vector<const Tensor*> src;
  std::set<std::string> expected;
  for (const auto& [name, p] : mine) {
    const std::string key = prefix + name;
    expected.insert(key);
    const Tensor* t = file.find(key);
    if (!t) throw std::runtime_error(file.path + ": " + key + ": missing (the " + type_ + " model needs it)");
    if (t->shape() != p.shape())
      throw std::runtime_error(file.path + ": " + key + ": shape " + t->shape().str() + " in the file, model expects " +
                               p.shape().str());
    src.push_back(t);
  }
  if (strict)
    for (const auto& [name, t] : file.tensors)
      if (name.compare(0, prefix.size(), prefix) == 0 && !expected.count(name))
        throw std::runtime_error(file.path + ": " + name + ": unexpected tensor (not a parameter of the " + type_ +
                                 " model)");
  for (size_t i = 0; i < mine.size(); ++i) {
    Tensor dst = mine[i].second;
    dst.copy_from(*src[i]);
  }
}

namespace {
void summary_rec(const Module& m, const std::string& name, int depth, std::ostringstream& os) {
  os << std::string(static_cast<size_t>(2 * depth), ' ') << (name.empty() ? "" : name + ": ") << m.describe();
  index_t own = 0;
  for (const auto& [n, p] : m.own_parameters()) own += p.numel();
  if (!m.own_parameters().empty()) {
    os << "  {";
    bool first = true;
    for (const auto& [n, p] : m.own_parameters()) {
      os << (first ? "" : ", ") << n << " " << p.shape().str();
      first = false;
    }
    os << "}  " << own << " params";
  } else if (!m.named_children().empty()) {
    os << "  (" << m.num_parameters() << " params)";
  }
  os << "\n";
  for (const auto& [n, c] : m.named_children()) summary_rec(*c, n, depth + 1, os);
}
}  // namespace

std::string summary(const Module& m, const std::string& name) {
  std::ostringstream os;
  summary_rec(m, name, 0, os);
  return os.str();
}

}  // namespace choreo::nn
