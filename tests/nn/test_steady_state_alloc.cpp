// No heap allocation in a warm training loop: small instances of both networks (and a graph of the
// remaining ops) take two training steps — forward, backward, optimizer step — and then a third
// step must make zero operator-new calls, at 1 and 2 threads; the same for inference. Tensor
// storage, graph nodes, tensor handles and backward closures all come from caches and pools
// (core/alloc.h, core/autograd.h), so any new per-step heap use (a std::function, a temporary
// vector in an op or a forward) makes this fail.
//
// This file replaces the global operator new of the test_nn binary with a counting one (the
// benchmark harness has its own, benchmarks/alloc_hook.cpp, which tests do not link).
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdlib>
#include <functional>
#include <new>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/alloc.h"
#include "core/autograd.h"
#include "core/ops.h"
#include "core/optim.h"
#include "nn/cau_predictor.h"
#include "nn/inpaint_net.h"
#include "tests/support/thread_scope.h"

namespace {
std::atomic<long> g_news{0};  // operator new calls on any thread (OpenMP workers included)

void* counted_alloc(std::size_t n) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* counted_aligned_alloc(std::size_t n, std::align_val_t al) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(al);
  if (void* p = std::aligned_alloc(a, (n + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void* operator new(std::size_t n, std::align_val_t a) { return counted_aligned_alloc(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_aligned_alloc(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
// The nothrow forms too: left to the runtime (e.g. AddressSanitizer's), they would hand out blocks
// that the free() above then releases with the wrong allocator.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return counted_aligned_alloc(n, a);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return counted_aligned_alloc(n, a);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

using namespace choreo;
using namespace choreo::nn;

namespace {

using choreo::test::ThreadScope;

// Runs `step` twice to warm up, then returns the operator-new calls made by a third run. The third
// run must also be served entirely from the caches: no tensor-storage miss and no small-object pool
// miss (those go to malloc, which the counter does not see).
long news_in_third_run(const std::function<void()>& step) {
  step();
  step();
  const AllocStats s0 = alloc_stats();
  const long before = g_news.load();
  step();
  const long news = g_news.load() - before;
  const AllocStats s1 = alloc_stats();
  CHECK(s1.system_allocs == s0.system_allocs);
  CHECK(s1.pool_system_allocs == s0.pool_system_allocs);
  return news;
}

CAUPredictorOptions small_cau() {
  CAUPredictorOptions o;
  o.in_channels = 3;
  o.window = 40;
  o.enc_channels = {4, 4};
  o.m_dim = 8;
  o.emb_dim = 6;
  o.hidden = 8;
  o.vocab = 10;
  return o;
}

InpaintNetOptions small_inpaint() {
  InpaintNetOptions o;
  o.params = 8;  // two quaternions per frame (for the geodesic term)
  o.frames = 16;
  o.feat = 6;
  o.feat_pad = 8;
  o.hidden = 8;
  o.frame_layers = 2;
  o.unet_channels = {4, 4};
  o.bottleneck = 4;
  return o;
}

}  // namespace

TEST_CASE("alloc: the counting operator new sees a heap allocation", "[alloc]") {
  // Guards the test below against a hook that silently counts nothing.
  const long before = g_news.load();
  auto* v = new std::vector<int>(1000);
  const long made = g_news.load() - before;
  delete v;
  CHECK(made >= 2);
  const long before_op = g_news.load();
  std::function<void()> f = [big = std::array<double, 16>{}] { (void)big; };  // too big for std::function's buffer
  CHECK(g_news.load() - before_op >= 1);
}

TEST_CASE("alloc: a warm CAUPredictor training step and greedy decoding make no heap allocation", "[alloc]") {
  Generator gen(3);
  CAUPredictor m(small_cau(), gen);
  const auto& o = m.options;
  const index_t B = 2, T = 5;
  Tensor windows = Tensor::empty({B, T, o.in_channels, o.window});
  fill_normal(windows, 0, 1, gen);
  std::vector<int> target(static_cast<size_t>(B * T)), y_prev(target.size());
  for (size_t i = 0; i < target.size(); ++i) {
    target[i] = static_cast<int>(gen.randint(static_cast<std::uint32_t>(o.vocab - 3)));
    y_prev[i] = i % T == 0 ? o.sod() : target[i - 1];
  }
  RMSprop opt(m.named_parameters(), RMSpropOptions{1e-3});
  const long nodes = live_nodes();
  auto train_step = [&] {
    opt.zero_grad();
    Tensor logp = m.forward(windows, y_prev);
    Tensor loss = nll_loss(reshape(logp, {B * T, o.vocab}), target);
    loss.backward();
    clip_grad_norm(opt.params(), 1.0);
    opt.step();
  };
  Tensor window1 = Tensor::empty({1, o.in_channels, o.window});
  std::vector<int> tokens;
  auto decode = [&] {
    NoGradGuard ng;
    Tensor h;
    int y = o.sod();
    tokens.clear();
    for (index_t t = 0; t < T; ++t) {
      std::copy(windows.data() + t * window1.numel(), windows.data() + (t + 1) * window1.numel(), window1.data());
      auto [lp, hn] = m.step(m.encode(window1), {y}, h);
      h = hn;
      const real* p = lp.data();
      y = static_cast<int>(std::max_element(p, p + o.vocab) - p);
      tokens.push_back(y);
    }
  };
  for (int threads : {1, 2}) {
    ThreadScope ts(threads);
    INFO("threads " << threads);
    CHECK(news_in_third_run(train_step) == 0);
    CHECK(news_in_third_run(decode) == 0);
    CHECK(live_nodes() == nodes);
  }
}

TEST_CASE("alloc: a warm InpaintNet training step and inference make no heap allocation", "[alloc]") {
  Generator gen(4);
  InpaintNet m(small_inpaint(), gen);
  const auto& o = m.options;
  const index_t N = 2;
  Tensor x = Tensor::empty({N, o.frames, o.params}), gt = Tensor::empty({N, o.frames, o.params});
  fill_normal(x, 0, 1, gen);
  fill_normal(gt, 0, 1, gen);
  Adam opt(m.named_parameters(), AdamOptions{});
  const long nodes = live_nodes();
  auto train_step = [&] {
    m.zero_grad();
    Tensor out = m.forward(x);
    Tensor q = reshape(out, {N, o.frames, o.params / 4, 4}), q_gt = reshape(gt, {N, o.frames, o.params / 4, 4});
    Tensor loss = add(l1_loss(out, gt), geodesic_loss(q, q_gt, Reduction::Mean));
    loss.backward();
    opt.step();
  };
  auto infer = [&] {
    NoGradGuard ng;
    Tensor out = m.forward(x);
    (void)out;
  };
  for (int threads : {1, 2}) {
    ThreadScope ts(threads);
    INFO("threads " << threads);
    CHECK(news_in_third_run(train_step) == 0);
    CHECK(news_in_third_run(infer) == 0);
    CHECK(live_nodes() == nodes);
  }
}

TEST_CASE("alloc: a warm step through every other op makes no heap allocation", "[alloc]") {
  // The ops the two networks do not use (broadcasting binaries, unaries, reductions, softmax,
  // dropout, matmul, linear, embedding, concat of many, the other losses), in one graph.
  Generator gen(5);
  Tensor a = Tensor::empty({3, 4}), b = Tensor::empty({4}), w = Tensor::empty({5, 4}), e = Tensor::empty({7, 4});
  for (Tensor* t : {&a, &b, &w, &e}) {
    fill_normal(*t, 0, 1, gen);
    t->set_requires_grad(true);
  }
  Tensor img = Tensor::empty({1, 2, 6, 6}), k = Tensor::empty({3, 2, 3, 3}), kb = Tensor::empty({3});
  for (Tensor* t : {&img, &k, &kb}) {
    fill_normal(*t, 0, 1, gen);
    t->set_requires_grad(true);
  }
  const std::vector<int> ids{1, 6, 0, 1, 3, 2};
  SGD opt(std::vector<Tensor>{a, b, w, e, img, k, kb}, SGDOptions{1e-3, 0.9});
  Generator drop(6);
  auto step = [&] {
    opt.zero_grad();
    Tensor u = div(mul(add(a, b), sub(a, b)), add_scalar(square(b), 1));                         // broadcast
    Tensor v = mul_scalar(add(sigmoid(u), tanh(neg(u))), 0.5);
    v = add(v, sqrt(add_scalar(exp(mul_scalar(abs(u), -1)), 1)));
    v = add(v, log(add_scalar(relu(u), 1)));
    v = dropout(v, 0.25, drop, true);
    Tensor m = matmul(v, transpose(w, 0, 1));                                                    // [3, 5]
    Tensor l = linear(v, w, Tensor());
    Tensor emb = reshape(embedding(e, ids, Shape{2, 3}), {6, 4});
    Tensor cat = concat({v, v, a, v, a, v, a, v}, 0);                                            // > inline edges
    Tensor c = conv2d(img, k, kb, Conv2dArgs{1, 1});
    Tensor loss = add(cross_entropy(m, {0, 4, 2}), mse_loss(l, m));
    loss = add(loss, sum(mean(softmax(emb, 1), 0)));
    loss = add(loss, mean(log_softmax(cat, -1)));
    loss = add(loss, sum(slice(pad(c, 3, 1, 1), 3, 0, 4)));
    loss.backward();
    opt.step();
  };
  const long nodes = live_nodes();
  for (int threads : {1, 2}) {
    ThreadScope ts(threads);
    INFO("threads " << threads);
    CHECK(news_in_third_run(step) == 0);
    CHECK(live_nodes() == nodes);
  }
}
