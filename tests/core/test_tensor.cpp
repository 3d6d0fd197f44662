// Tensor storage, shapes, the caching allocator and the autograd graph's life cycle.
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>

#include "core/alloc.h"
#include "core/autograd.h"
#include "core/rng.h"
#include "core/tensor.h"

using namespace choreo;

TEST_CASE("tensor: shapes, construction and shape errors name both shapes", "[tensor]") {
  Tensor t = Tensor::from({2, 3}, {1, 2, 3, 4, 5, 6});
  CHECK(t.numel() == 6);
  CHECK(t.shape().str() == "[2, 3]");
  CHECK(t.mat(2, 3)(1, 2) == 6);
  CHECK(reinterpret_cast<std::uintptr_t>(t.data()) % 64 == 0);
  Tensor u = Tensor::zeros({3, 2});
  try {
    u.copy_from(t);
    FAIL("copy_from accepted mismatched shapes");
  } catch (const std::invalid_argument& e) {
    std::string msg = e.what();
    CHECK(msg.find("[3, 2]") != std::string::npos);
    CHECK(msg.find("[2, 3]") != std::string::npos);
  }
  CHECK_THROWS(Tensor::from({2, 2}, {1, 2, 3}));
  CHECK_THROWS(Shape({1, 2, 3, 4, 5}));
}

TEST_CASE("alloc: a freed block of the same size is reused, not fetched again", "[tensor]") {
  { Tensor a = Tensor::empty({1234, 77}); }
  AllocStats before = alloc_stats();
  { Tensor b = Tensor::empty({1234, 77}); }
  AllocStats after = alloc_stats();
  CHECK(after.system_allocs == before.system_allocs);
  CHECK(after.cache_hits == before.cache_hits + 1);
}

TEST_CASE("alloc: large blocks start on a 2 MiB boundary (huge pages), small ones on 64 bytes", "[tensor]") {
  // 5 MB and 9 MB (not multiples of 2 MiB, so the rounding is exercised), then a small block.
  for (std::size_t bytes : {std::size_t(5) << 20, std::size_t(9) << 20 | 4096, std::size_t(1000)}) {
    void* p = cached_alloc(bytes);
    const auto addr = reinterpret_cast<std::uintptr_t>(p);
    CHECK(addr % 64 == 0);
#if defined(__linux__)
    if (bytes >= (std::size_t(4) << 20)) CHECK(addr % (std::size_t(2) << 20) == 0);
#endif
    std::memset(p, 1, bytes);  // the whole requested size is usable
    cached_free(p, bytes);
  }
}

TEST_CASE("autograd: a recorded node adds into input grads and the graph is freed", "[autograd]") {
  Tensor x = Tensor::from({3}, {1, 2, 3}, true);
  long nodes_before = live_nodes();
  {
    Tensor y = Tensor::empty({3});
    for (int i = 0; i < 3; ++i) y.data()[i] = 2 * x.data()[i];
    record(y, "double", {x}, [x](TensorImpl& out) {
      real* gx = grad_of(x);
      for (int i = 0; i < 3; ++i) gx[i] += 2 * out.grad.data()[i];
    });
    CHECK(live_nodes() == nodes_before + 1);
    y.backward(Tensor::from({3}, {1, 10, 100}));
    CHECK(live_nodes() == nodes_before);
  }
  CHECK(x.grad()[0] == 2);
  CHECK(x.grad()[2] == 200);
  {
    NoGradGuard ng;
    Tensor y = Tensor::empty({3});
    record(y, "double", {x}, [](TensorImpl&) {});
    CHECK(y.is_leaf());
  }
}

TEST_CASE("rng: Philox fills depend only on seed and draw order", "[rng]") {
  Generator g1(42), g2(42), g3(43);
  Tensor a = Tensor::empty({1001}), b = Tensor::empty({1001}), c = Tensor::empty({1001});
  fill_uniform(a, -1, 1, g1);
  fill_uniform(b, -1, 1, g2);
  fill_uniform(c, -1, 1, g3);
  CHECK(a.to_vector() == b.to_vector());
  CHECK(a.to_vector() != c.to_vector());
  double mean = 0;
  for (real v : a.to_vector()) {
    CHECK(v >= -1);
    CHECK(v < 1);
    mean += v;
  }
  CHECK(std::abs(mean / 1001) < 0.1);
  Tensor n = Tensor::empty({20000});
  fill_normal(n, 0, 1, g1);
  double m = 0, v2 = 0;
  for (real v : n.to_vector()) m += v, v2 += double(v) * v;
  m /= 20000;
  v2 = v2 / 20000 - m * m;
  CHECK(std::abs(m) < 0.03);
  CHECK(std::abs(v2 - 1) < 0.05);
  // Philox4x32-10 known-answer vector from Random123 (counter 0, key 0).
  auto r = philox4x32({0, 0, 0, 0}, {0, 0});
  CHECK(r[0] == 0x6627e8d5u);
  CHECK(r[1] == 0xe169c58du);
  CHECK(r[2] == 0xbc57ac4cu);
  CHECK(r[3] == 0x9b00dbd8u);
}
