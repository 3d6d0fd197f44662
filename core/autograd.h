// Reverse-mode autograd: the graph node type, grad mode (no_grad scopes) and the backward walk.
//
// One node type only. An op that records itself creates a Node whose `backward` closure reads the
// output's gradient and *adds* into its inputs' gradients; everything the closure needs from the
// forward pass (inputs, saved activations) is captured by the closure and freed with the node.
#pragma once
#include <functional>
#include <vector>

#include "core/tensor.h"

namespace choreo {

struct Node {
  const char* op = "?";          // op name, for graph dumps and errors
  std::vector<Tensor> inputs;    // graph edges (the tensors whose grads this node feeds)
  std::function<void(TensorImpl& out)> backward;  // reads out.grad, adds into inputs' grads
};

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
bool needs_grad(const std::vector<Tensor>& inputs);

// Makes `out` a non-leaf produced by a node with these inputs and backward rule. No-op when
// recording is off for these inputs. Returns out for chaining.
Tensor& record(Tensor& out, const char* op, std::vector<Tensor> inputs,
               std::function<void(TensorImpl& out)> backward);

// Gradient buffer of an input, for use inside backward closures: nullptr when that input does not
// require a gradient (so the closure can skip the work).
real* grad_of(const Tensor& t);

// Walks the graph from `root` (whose grad is already seeded) in reverse topological order.
void run_backward(Tensor& root);

// Number of live graph nodes (for tests that check the graph is freed after backward).
long live_nodes();

}  // namespace choreo
