// Reverse-mode autograd: how an op records its derivative rule, how a rule reads and writes
// gradients, and the backward walk. Every derivative rule is the lambda an op passes to record(),
// next to its forward in core/ops_*.cpp; docs/engine.md walks through the whole algorithm.
//
// The algorithm, in the order this header declares it:
//   1. Grad mode. Recording is on unless a NoGradGuard is alive on this thread.
//   2. record(out, "op", {inputs…}, rule). After computing its forward, an op attaches one node to
//      `out`: its inputs (the graph edges) and its rule, a closure `void(TensorImpl& out)` that reads
//      out.grad and ADDS into the inputs' gradients. Whatever the rule needs from the forward pass
//      (inputs, saved activations) the closure captures, and it is freed with the node.
//   3. Inside a rule: grad_of / grad_slot give an input's gradient buffer (nullptr when that input
//      needs none, so the rule can skip the work); pass_grad_through and grad_is_scratch let a rule
//      reuse out.grad instead of copying it.
//   4. run_backward(root): visit every tensor after everything computed from it (reverse topological
//      order), run its rule, drop intermediate gradients, and release the graph.
//
// The second half of the file ("The graph node and its allocation machinery") is how recording
// stays free of heap allocations once a training loop is warm: the node comes from the
// small-object pool (core/alloc.h), its inputs sit in an inline array, and the closure is stored in
// a fixed buffer inside the node (BackwardFn) rather than in a std::function. run_backward reuses
// per-thread work lists and marks visited tensors with an epoch stamp instead of a hash set
// (core/autograd.cpp). None of it changes what the algorithm computes.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/alloc.h"
#include "core/tensor.h"

namespace choreo {

class NodeInputs;  // the graph edges of a node (defined below, with the node)

// ==== 1. Grad mode ================================================================================

// Grad mode is per thread; NoGradGuard turns recording off for its scope (inference).
bool grad_enabled();
class NoGradGuard {
 public:
  NoGradGuard();
  ~NoGradGuard();
  NoGradGuard(const NoGradGuard&) = delete;
  NoGradGuard& operator=(const NoGradGuard&) = delete;

 private:
  bool prev_;
};

// True if an op on these inputs must be recorded (grad mode on and some input requires grad).
bool needs_grad(std::initializer_list<const Tensor*> inputs);
bool needs_grad(const NodeInputs& inputs);

// ==== 2. Recording an op ==========================================================================

// Makes `out` a non-leaf produced by a node with these inputs and backward rule. No-op when
// recording is off for these inputs (the closure is then just dropped). Returns out for chaining.
template <class F>
Tensor& record(Tensor& out, const char* op, NodeInputs inputs, F&& backward);

// ==== 3. Inside a rule: the gradient accessors ====================================================

// Gradient buffer of an input, for use inside backward closures: nullptr when that input does not
// require a gradient (so the closure can skip the work).
real* grad_of(const Tensor& t);

// For rules that can write their result instead of adding it (most activations receive exactly one
// gradient, so zero-filling a buffer only to add into it would be a wasted pass over memory): the
// input's gradient buffer, and `fresh` when it was just created — uninitialised, so the rule must
// write every element rather than add. data is nullptr when the input does not require a gradient.
struct GradSlot {
  real* data = nullptr;
  bool fresh = false;
};
GradSlot grad_slot(const Tensor& t);

// A rule whose input gradient *is* its output gradient (same number of elements, e.g. reshape) can
// hand the buffer over instead of copying it: moves out.grad into `in` when `in` has no gradient yet
// and `out` is not the walk's root (whose gradient the caller may still read). False: add instead.
bool pass_grad_through(TensorImpl& out, const Tensor& in);

// True when out's gradient is dropped right after its rule runs (out is not the walk's root), so
// the rule may use that buffer as scratch — e.g. mask it in place.
bool grad_is_scratch(const TensorImpl& out);

// ==== 4. The backward walk ========================================================================

// Walks the graph from `root` (whose grad is already seeded) in reverse topological order.
void run_backward(Tensor& root);

// Number of live graph nodes (for tests that check the graph is freed after backward).
long live_nodes();

// ==== The graph node and its allocation machinery =================================================

// The graph edges of a node: the tensors whose gradients it feeds. Up to kInline inputs are stored
// inline (every op but a concat of many tensors); more spill into a vector whose storage also comes
// from the small-object pool.
class NodeInputs {
 public:
  static constexpr std::size_t kInline = 6;  // the GRU op has the most: x, w_ih, w_hh, h0, b_ih, b_hh
  NodeInputs() = default;
  NodeInputs(std::initializer_list<Tensor> ts) : NodeInputs(ts.begin(), ts.size()) {}
  NodeInputs(const std::vector<Tensor>& ts) : NodeInputs(ts.data(), ts.size()) {}
  NodeInputs(const Tensor* ts, std::size_t n);
  void push_back(const Tensor& t);  // for optional inputs (a bias)
  std::size_t size() const { return n_; }
  const Tensor* begin() const { return n_ <= kInline ? inline_.data() : more_.data(); }
  const Tensor* end() const { return begin() + n_; }
  const Tensor& operator[](std::size_t i) const { return begin()[i]; }

 private:
  std::array<Tensor, kInline> inline_;
  std::vector<Tensor, PoolAllocator<Tensor>> more_;  // all inputs, when there are more than kInline
  std::size_t n_ = 0;
};

// A node's derivative rule: a closure `void(TensorImpl& out)` stored in place (no heap). Captures
// must fit in kCapacity bytes — checked at compile time where the op records itself. Move-only
// captures are fine (a closure is never copied).
class BackwardFn {
 public:
  static constexpr std::size_t kCapacity = 192;  // the largest rule (broadcast binary op) needs 176
  BackwardFn() = default;
  ~BackwardFn() { reset(); }
  BackwardFn(const BackwardFn&) = delete;
  BackwardFn& operator=(const BackwardFn&) = delete;

  template <class F>
  void emplace(F&& f) {
    using Fn = std::decay_t<F>;
    static_assert(sizeof(Fn) <= kCapacity,
                  "backward closure captures too much: save less (or raise BackwardFn::kCapacity)");
    static_assert(alignof(Fn) <= alignof(std::max_align_t), "backward closure is over-aligned");
    reset();
    ::new (static_cast<void*>(buf_)) Fn(std::forward<F>(f));
    call_ = [](void* p, TensorImpl& out) { (*static_cast<Fn*>(p))(out); };
    destroy_ = [](void* p) { static_cast<Fn*>(p)->~Fn(); };
  }
  void operator()(TensorImpl& out) { call_(buf_, out); }
  explicit operator bool() const { return call_ != nullptr; }
  void reset() {
    if (destroy_) destroy_(buf_);
    call_ = nullptr;
    destroy_ = nullptr;
  }

 private:
  alignas(std::max_align_t) unsigned char buf_[kCapacity];
  void (*call_)(void*, TensorImpl&) = nullptr;
  void (*destroy_)(void*) = nullptr;
};

// The one graph node type: the op's name, its inputs and its rule, made by record().
struct Node {
  const char* op = "?";  // op name, for graph dumps and errors
  NodeInputs inputs;     // graph edges (the tensors whose grads this node feeds)
  BackwardFn backward;   // reads out.grad, adds into inputs' grads (a rule may read out.grad_fn->inputs)
};

namespace detail {
std::shared_ptr<Node> make_node(const char* op, NodeInputs&& inputs);  // pooled, counted by live_nodes()
void attach_node(Tensor& out, std::shared_ptr<Node> node);
}  // namespace detail

// record() itself: make a pooled node, store the rule in it, hang it on `out`.
template <class F>
Tensor& record(Tensor& out, const char* op, NodeInputs inputs, F&& backward) {
  if (!needs_grad(inputs)) return out;
  std::shared_ptr<Node> node = detail::make_node(op, std::move(inputs));
  node->backward.emplace(std::forward<F>(backward));
  detail::attach_node(out, std::move(node));
  return out;
}

}  // namespace choreo
