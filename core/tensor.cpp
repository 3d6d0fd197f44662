// Tensor storage, construction and element access (the math lives in the ops files).
#include "core/tensor.h"

#include <cstring>
#include <sstream>
#include <stdexcept>

#include "core/alloc.h"
#include "core/autograd.h"

namespace choreo {

Shape::Shape(std::initializer_list<index_t> dims) {
  if (dims.size() > 4) throw std::invalid_argument("Shape: at most 4 dims, got " + std::to_string(dims.size()));
  ndim = static_cast<int>(dims.size());
  int i = 0;
  for (index_t v : dims) {
    if (v < 0) throw std::invalid_argument("Shape: negative dimension");
    d[static_cast<size_t>(i++)] = v;
  }
}

Shape Shape::of(const std::vector<index_t>& dims) {
  if (dims.size() > 4) throw std::invalid_argument("Shape: at most 4 dims, got " + std::to_string(dims.size()));
  Shape s;
  s.ndim = static_cast<int>(dims.size());
  for (size_t i = 0; i < dims.size(); ++i) {
    if (dims[i] < 0) throw std::invalid_argument("Shape: negative dimension");
    s.d[i] = dims[i];
  }
  return s;
}

index_t Shape::numel() const {
  index_t n = 1;
  for (int i = 0; i < ndim; ++i) n *= d[static_cast<size_t>(i)];
  return n;
}

bool Shape::operator==(const Shape& o) const {
  if (ndim != o.ndim) return false;
  for (int i = 0; i < ndim; ++i)
    if (d[static_cast<size_t>(i)] != o.d[static_cast<size_t>(i)]) return false;
  return true;
}

std::string Shape::str() const {
  std::ostringstream os;
  os << '[';
  for (int i = 0; i < ndim; ++i) os << (i ? ", " : "") << d[static_cast<size_t>(i)];
  os << ']';
  return os.str();
}

void check_same_shape(const char* what, const Shape& a, const Shape& b) {
  if (a != b) throw std::invalid_argument(std::string(what) + ": shape " + a.str() + " vs " + b.str());
}

// ---- Buffer -------------------------------------------------------------------------------------

Buffer::Buffer(index_t n) : n_(n) {
  if (n > 0) p_ = static_cast<real*>(cached_alloc(static_cast<size_t>(n) * sizeof(real)));
}
Buffer::~Buffer() { cached_free(p_, static_cast<size_t>(n_) * sizeof(real)); }
Buffer::Buffer(Buffer&& o) noexcept : p_(o.p_), n_(o.n_) {
  o.p_ = nullptr;
  o.n_ = 0;
}
Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    cached_free(p_, static_cast<size_t>(n_) * sizeof(real));
    p_ = o.p_;
    n_ = o.n_;
    o.p_ = nullptr;
    o.n_ = 0;
  }
  return *this;
}
void Buffer::zero() {
  if (n_ > 0) std::memset(p_, 0, static_cast<size_t>(n_) * sizeof(real));
}

// ---- Tensor -------------------------------------------------------------------------------------

Tensor Tensor::empty(const Shape& s, bool requires_grad) {
  auto impl = std::allocate_shared<TensorImpl>(PoolAllocator<TensorImpl>());
  impl->shape = s;
  impl->data = Buffer(s.numel());
  impl->requires_grad = requires_grad;
  return Tensor(std::move(impl));
}

Tensor Tensor::zeros(const Shape& s, bool requires_grad) {
  Tensor t = empty(s, requires_grad);
  t.impl_->data.zero();
  return t;
}

Tensor Tensor::full(const Shape& s, real v, bool requires_grad) {
  Tensor t = empty(s, requires_grad);
  real* p = t.data();
  for (index_t i = 0; i < t.numel(); ++i) p[i] = v;
  return t;
}

Tensor Tensor::from(const Shape& s, const std::vector<real>& values, bool requires_grad) {
  if (static_cast<index_t>(values.size()) != s.numel())
    throw std::invalid_argument("Tensor::from: " + std::to_string(values.size()) + " values for shape " + s.str());
  Tensor t = empty(s, requires_grad);
  if (!values.empty()) std::memcpy(t.data(), values.data(), values.size() * sizeof(real));
  return t;
}

real Tensor::item() const {
  if (numel() != 1) throw std::invalid_argument("item(): tensor of shape " + shape().str() + " is not one element");
  return data()[0];
}

std::vector<real> Tensor::to_vector() const { return std::vector<real>(data(), data() + numel()); }

real* Tensor::grad() {
  if (impl_->grad.size() != numel()) {
    impl_->grad = Buffer(numel());
    impl_->grad.zero();
  }
  return impl_->grad.data();
}

real* Tensor::grad_for_write(bool& fresh) {
  fresh = impl_->grad.size() != numel();
  if (fresh) impl_->grad = Buffer(numel());
  return impl_->grad.data();
}

Tensor Tensor::grad_tensor() const {
  Tensor g = zeros(shape());
  if (has_grad()) std::memcpy(g.data(), impl_->grad.data(), static_cast<size_t>(numel()) * sizeof(real));
  return g;
}

void Tensor::zero_grad() {
  if (has_grad()) impl_->grad.zero();
}

Tensor& Tensor::set_requires_grad(bool r) {
  if (!r && !is_leaf()) throw std::invalid_argument("set_requires_grad(false) on a non-leaf tensor");
  impl_->requires_grad = r;
  return *this;
}

Tensor Tensor::detach() const {
  Tensor t = empty(shape());
  if (numel() > 0) std::memcpy(t.data(), data(), static_cast<size_t>(numel()) * sizeof(real));
  return t;
}

void Tensor::copy_from(const Tensor& src) {
  check_same_shape("copy_from", shape(), src.shape());
  if (numel() > 0) std::memcpy(data(), src.data(), static_cast<size_t>(numel()) * sizeof(real));
}

MatMap Tensor::mat(index_t rows, index_t cols) {
  if (rows * cols != numel())
    throw std::invalid_argument("mat(" + std::to_string(rows) + ", " + std::to_string(cols) + ") of shape " + shape().str());
  return MatMap(data(), rows, cols);
}
ConstMatMap Tensor::mat(index_t rows, index_t cols) const {
  if (rows * cols != numel())
    throw std::invalid_argument("mat(" + std::to_string(rows) + ", " + std::to_string(cols) + ") of shape " + shape().str());
  return ConstMatMap(data(), rows, cols);
}

void Tensor::backward() {
  if (numel() != 1)
    throw std::invalid_argument("backward(): needs a one-element tensor, got shape " + shape().str() +
                                " (pass a seed gradient)");
  grad()[0] += 1;
  run_backward(*this);
}

void Tensor::backward(const Tensor& seed) {
  check_same_shape("backward(seed)", shape(), seed.shape());
  real* g = grad();
  const real* s = seed.data();
  for (index_t i = 0; i < numel(); ++i) g[i] += s[i];
  run_backward(*this);
}

}  // namespace choreo
