// The backward walk: topological order by iterative DFS, then each node's rule in reverse order.
// Afterwards every visited node is released (the graph's memory is freed) and the gradients of
// intermediate (non-leaf) tensors are dropped; leaves that require grad keep theirs. Also the node
// bookkeeping (pooled nodes, inline inputs) that keeps recording free of heap allocations.
#include "core/autograd.h"

#include <atomic>
#include <utility>

#include "core/alloc.h"

namespace choreo {
namespace {
thread_local bool g_grad_enabled = true;
std::atomic<long> g_live_nodes{0};
std::atomic<std::uint64_t> g_walk_epoch{0};  // one fresh value per run_backward
thread_local const TensorImpl* tl_walk_root = nullptr;  // the root of this thread's current walk

struct CountedNode : Node {
  CountedNode() { g_live_nodes++; }
  ~CountedNode() { g_live_nodes--; }
};
}  // namespace

// ---- NodeInputs ---------------------------------------------------------------------------------

NodeInputs::NodeInputs(const Tensor* ts, std::size_t n) : n_(n) {
  if (n <= kInline) {
    for (std::size_t i = 0; i < n; ++i) inline_[i] = ts[i];
  } else {
    more_.assign(ts, ts + n);
  }
}

void NodeInputs::push_back(const Tensor& t) {
  if (n_ < kInline) {
    inline_[n_++] = t;
    return;
  }
  if (n_ == kInline) {  // spill: from now on every input lives in more_
    more_.reserve(2 * kInline);
    for (Tensor& x : inline_) more_.push_back(std::move(x));
  }
  more_.push_back(t);
  ++n_;
}

// ---- grad mode and recording --------------------------------------------------------------------

bool grad_enabled() { return g_grad_enabled; }
NoGradGuard::NoGradGuard() : prev_(g_grad_enabled) { g_grad_enabled = false; }
NoGradGuard::~NoGradGuard() { g_grad_enabled = prev_; }

bool needs_grad(std::initializer_list<const Tensor*> inputs) {
  if (!g_grad_enabled) return false;
  for (const Tensor* t : inputs)
    if (t && t->defined() && t->requires_grad()) return true;
  return false;
}
bool needs_grad(const NodeInputs& inputs) {
  if (!g_grad_enabled) return false;
  for (const Tensor& t : inputs)
    if (t.defined() && t.requires_grad()) return true;
  return false;
}

namespace detail {
std::shared_ptr<Node> make_node(const char* op, NodeInputs&& inputs) {
  // Node and reference counts in one block from the small-object pool.
  std::shared_ptr<CountedNode> node = std::allocate_shared<CountedNode>(PoolAllocator<CountedNode>());
  node->op = op;
  node->inputs = std::move(inputs);
  return node;
}
void attach_node(Tensor& out, std::shared_ptr<Node> node) {
  out.impl()->grad_fn = std::move(node);
  out.impl()->requires_grad = true;
}
}  // namespace detail

real* grad_of(const Tensor& t) {
  if (!t.defined() || !t.requires_grad()) return nullptr;
  return const_cast<Tensor&>(t).grad();
}

GradSlot grad_slot(const Tensor& t) {
  GradSlot s;
  if (t.defined() && t.requires_grad()) s.data = const_cast<Tensor&>(t).grad_for_write(s.fresh);
  return s;
}

bool pass_grad_through(TensorImpl& out, const Tensor& in) {
  if (&out == tl_walk_root || !in.defined() || !in.requires_grad() || in.has_grad() ||
      out.grad.size() != in.numel())
    return false;
  in.impl()->grad = std::move(out.grad);
  return true;
}

bool grad_is_scratch(const TensorImpl& out) { return tl_walk_root != nullptr && &out != tl_walk_root; }

// ---- backward -----------------------------------------------------------------------------------

void run_backward(Tensor& root) {
  // Work lists reused across calls on this thread (they keep their capacity, so a warm training loop
  // allocates nothing here). Taken out for the duration of the walk: a nested call (none today)
  // would get empty ones instead of clobbering these.
  thread_local std::vector<TensorImpl*> tl_order;
  thread_local std::vector<std::pair<TensorImpl*, std::size_t>> tl_stack;
  std::vector<TensorImpl*> order = std::move(tl_order);
  std::vector<std::pair<TensorImpl*, std::size_t>> stack = std::move(tl_stack);
  order.clear();
  stack.clear();
  // A tensor is visited iff its stamp equals this walk's epoch (a fresh number: no stale marks to
  // clear). Two threads may walk disjoint graphs at once; one graph is walked by one thread.
  const std::uint64_t epoch = ++g_walk_epoch;
  struct RootScope {  // restores the outer root even if a rule throws
    const TensorImpl* prev;
    explicit RootScope(const TensorImpl* r) : prev(tl_walk_root) { tl_walk_root = r; }
    ~RootScope() { tl_walk_root = prev; }
  } root_scope(root.impl());

  // Iterative post-order DFS over tensors that have a grad_fn.
  if (root.impl()->grad_fn) {
    stack.push_back({root.impl(), 0});
    root.impl()->visit_epoch = epoch;
  }
  while (!stack.empty()) {
    auto& [t, next] = stack.back();
    Node* n = t->grad_fn.get();
    if (next < n->inputs.size()) {
      TensorImpl* in = n->inputs[next++].impl();
      if (in && in->grad_fn && in->visit_epoch != epoch) {
        in->visit_epoch = epoch;
        stack.push_back({in, 0});
      }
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

  order.clear();
  tl_order = std::move(order);
  tl_stack = std::move(stack);
}

long live_nodes() { return g_live_nodes.load(); }

}  // namespace choreo
