// Tensor: contiguous row-major storage of up to 4 dimensions, with an optional gradient buffer and a
// link to the autograd node that produced it. `real` is float, or double in the *64 test build
// (-DCHOREO_REAL=double) that the finite-difference gradient checks use.
#pragma once
#include <array>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#ifndef CHOREO_REAL
#define CHOREO_REAL float
#endif

namespace choreo {

using real = CHOREO_REAL;
using index_t = std::int64_t;

// Shape of at most 4 dims. Shape{} is a scalar (ndim 0, one element).
struct Shape {
  int ndim = 0;
  std::array<index_t, 4> d{{1, 1, 1, 1}};

  Shape() = default;
  Shape(std::initializer_list<index_t> dims);
  static Shape of(const std::vector<index_t>& dims);

  index_t operator[](int i) const { return d[static_cast<size_t>(i < 0 ? i + ndim : i)]; }
  index_t numel() const;
  std::vector<index_t> vec() const { return std::vector<index_t>(d.begin(), d.begin() + ndim); }
  bool operator==(const Shape& o) const;
  bool operator!=(const Shape& o) const { return !(*this == o); }
  std::string str() const;  // "[48, 32, 192, 96]"
};

// 64-byte aligned buffer of reals. Blocks come from a size-keyed cache (core/alloc.h) so a training
// loop that asks for the same shapes every step stops touching fresh pages after the first step.
class Buffer {
 public:
  Buffer() = default;
  explicit Buffer(index_t n);  // uninitialised
  ~Buffer();
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  Buffer(Buffer&& o) noexcept;
  Buffer& operator=(Buffer&& o) noexcept;
  real* data() { return p_; }
  const real* data() const { return p_; }
  index_t size() const { return n_; }
  void zero();

 private:
  real* p_ = nullptr;
  index_t n_ = 0;
};

struct Node;

// Created by Tensor::empty in one pooled block with its reference counts (core/alloc.h), so making a
// tensor in a training loop's steady state does not touch the heap.
struct TensorImpl {
  Shape shape;
  Buffer data;
  Buffer grad;                    // empty until a gradient arrives (lazily zero-filled)
  bool requires_grad = false;
  std::shared_ptr<Node> grad_fn;  // the op that produced this tensor; empty for leaves
  std::string name;               // optional, for error messages and graph dumps
  std::uint64_t visit_epoch = 0;  // run_backward's "already visited in this walk" stamp (no hash set)
};

using MatMap = Eigen::Map<Eigen::Matrix<real, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>, Eigen::Aligned64>;
using ConstMatMap =
    Eigen::Map<const Eigen::Matrix<real, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>, Eigen::Aligned64>;
using VecMap = Eigen::Map<Eigen::Matrix<real, Eigen::Dynamic, 1>, Eigen::Aligned64>;

// A handle: copies share storage (like torch.Tensor). Default-constructed = undefined.
class Tensor {
 public:
  Tensor() = default;
  explicit Tensor(std::shared_ptr<TensorImpl> impl) : impl_(std::move(impl)) {}

  static Tensor empty(const Shape& s, bool requires_grad = false);  // uninitialised values
  static Tensor zeros(const Shape& s, bool requires_grad = false);
  static Tensor full(const Shape& s, real v, bool requires_grad = false);
  static Tensor from(const Shape& s, const std::vector<real>& values, bool requires_grad = false);
  static Tensor scalar(real v, bool requires_grad = false) { return full(Shape{}, v, requires_grad); }

  bool defined() const { return impl_ != nullptr; }
  const Shape& shape() const { return impl_->shape; }
  int dim() const { return impl_->shape.ndim; }
  index_t size(int i) const { return impl_->shape[i]; }
  index_t numel() const { return impl_->shape.numel(); }

  real* data() { return impl_->data.data(); }
  const real* data() const { return impl_->data.data(); }
  real item() const;  // the value of a one-element tensor
  std::vector<real> to_vector() const;

  // Gradient access. grad() allocates a zero-filled buffer on first use.
  bool has_grad() const { return impl_->grad.size() > 0; }
  real* grad();
  // The gradient buffer for a rule that can write instead of add: when it does not exist yet it is
  // created *uninitialised* and `fresh` is set — the caller must then write every element.
  real* grad_for_write(bool& fresh);
  const real* grad_or_null() const { return has_grad() ? impl_->grad.data() : nullptr; }
  Tensor grad_tensor() const;  // a copy of the gradient as a tensor (zeros if none)
  void zero_grad();            // zero-fills an existing gradient buffer (keeps the memory)

  bool requires_grad() const { return impl_->requires_grad; }
  Tensor& set_requires_grad(bool r);
  const std::shared_ptr<Node>& grad_fn() const { return impl_->grad_fn; }
  bool is_leaf() const { return impl_->grad_fn == nullptr; }

  // Reverse-mode: seeds d(this)/d(this) = 1 (a scalar) or `seed` (same shape), then walks the graph
  // in reverse topological order adding into every reachable gradient. Frees the graph afterwards.
  void backward();
  void backward(const Tensor& seed);

  Tensor detach() const;  // shares no storage: a fresh leaf copy of the values
  Tensor clone() const { return detach(); }
  void copy_from(const Tensor& src);  // value copy, shapes must match

  MatMap mat(index_t rows, index_t cols);  // Eigen view of the data, rows*cols == numel
  ConstMatMap mat(index_t rows, index_t cols) const;

  TensorImpl* impl() const { return impl_.get(); }
  const std::shared_ptr<TensorImpl>& impl_ptr() const { return impl_; }
  std::string name() const { return impl_->name; }
  Tensor& set_name(std::string n) {
    impl_->name = std::move(n);
    return *this;
  }

 private:
  std::shared_ptr<TensorImpl> impl_;
};

// Throws std::invalid_argument("<what>: shape [..] vs [..]") when shapes differ.
void check_same_shape(const char* what, const Shape& a, const Shape& b);

}  // namespace choreo
