// The backward walk: topological order by iterative DFS, then each node's rule in reverse order.
// Afterwards every visited node is released (the graph's memory is freed) and the gradients of
// intermediate (non-leaf) tensors are dropped; leaves that require grad keep theirs.
#include "core/autograd.h"

#include <atomic>
#include <unordered_set>
#include <utility>

namespace choreo {
namespace {
thread_local bool g_grad_enabled = true;
std::atomic<long> g_live_nodes{0};

struct CountedNode : Node {
  CountedNode() { g_live_nodes++; }
  ~CountedNode() { g_live_nodes--; }
};
}  // namespace

bool grad_enabled() { return g_grad_enabled; }
NoGradGuard::NoGradGuard() : prev_(g_grad_enabled) { g_grad_enabled = false; }
NoGradGuard::~NoGradGuard() { g_grad_enabled = prev_; }

bool needs_grad(std::initializer_list<const Tensor*> inputs) {
  if (!g_grad_enabled) return false;
  for (const Tensor* t : inputs)
    if (t && t->defined() && t->requires_grad()) return true;
  return false;
}
bool needs_grad(const std::vector<Tensor>& inputs) {
  if (!g_grad_enabled) return false;
  for (const Tensor& t : inputs)
    if (t.defined() && t.requires_grad()) return true;
  return false;
}

Tensor& record(Tensor& out, const char* op, std::vector<Tensor> inputs,
               std::function<void(TensorImpl& out)> backward) {
  if (!needs_grad(inputs)) return out;
  auto node = std::make_shared<CountedNode>();
  node->op = op;
  node->inputs = std::move(inputs);
  node->backward = std::move(backward);
  out.impl()->grad_fn = std::move(node);
  out.impl()->requires_grad = true;
  return out;
}

real* grad_of(const Tensor& t) {
  if (!t.defined() || !t.requires_grad()) return nullptr;
  return const_cast<Tensor&>(t).grad();
}

void run_backward(Tensor& root) {
  // Iterative post-order DFS over tensors that have a grad_fn.
  std::vector<TensorImpl*> order;
  std::unordered_set<TensorImpl*> seen;
  std::vector<std::pair<TensorImpl*, size_t>> stack;
  if (root.impl()->grad_fn) {
    stack.push_back({root.impl(), 0});
    seen.insert(root.impl());
  }
  while (!stack.empty()) {
    auto& [t, next] = stack.back();
    Node* n = t->grad_fn.get();
    if (next < n->inputs.size()) {
      TensorImpl* in = n->inputs[next++].impl();
      if (in && in->grad_fn && seen.insert(in).second) stack.push_back({in, 0});
    } else {
      order.push_back(t);
      stack.pop_back();
    }
  }
  // `order` is post-order (inputs before outputs): run it backwards.
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    TensorImpl* t = *it;
    if (t->grad.size() == 0) {  // nothing flowed here (e.g. an unused output): skip the rule
      continue;
    }
    t->grad_fn->backward(*t);
    // This node's output gradient is consumed; drop it and the node (unless it is the root, whose
    // gradient the caller may still want to read).
    if (t != root.impl()) t->grad = Buffer();
  }
  // Free the graph: releasing nodes releases saved tensors and edges.
  for (TensorImpl* t : order) t->grad_fn.reset();
}

long live_nodes() { return g_live_nodes.load(); }

}  // namespace choreo
