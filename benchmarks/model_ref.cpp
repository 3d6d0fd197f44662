// Reference forwards of InpaintNet and CAUPredictor from the *_ref kernels (see model_ref.h). They walk
// the model's module tree, so they follow whatever layers the model was built with.
#include "benchmarks/model_ref.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/kernels.h"

namespace choreo::bench {
namespace {

// One sample's activation: [C, H, W] (H = 1 for sequences).
struct Act {
  std::vector<real> v;
  index_t C = 0, H = 1, W = 0;
};

void relu_ref(Act& a) {
  for (real& x : a.v) x = std::max(x, real(0));
}

Act apply(const nn::Module& m, const Act& a);

Act apply_seq(const nn::Module& s, Act a) {
  for (const auto& [name, child] : s.named_children()) a = apply(*child, a);
  return a;
}

Act apply(const nn::Module& m, const Act& a) {
  if (auto* c = dynamic_cast<const nn::Conv1d*>(&m)) {
    const auto& o = c->options;
    const auto g = kernels::conv1d_geom(1, a.C, a.W, o.out_channels(), o.kernel_size(), o.stride(), o.padding(),
                                        o.dilation());
    Act r{std::vector<real>(static_cast<size_t>(g.Co * g.Wo)), g.Co, 1, g.Wo};
    kernels::conv1d_forward_ref(r.v.data(), a.v.data(), c->weight.data(), c->bias.defined() ? c->bias.data() : nullptr,
                                g);
    return r;
  }
  if (auto* c = dynamic_cast<const nn::Conv2d*>(&m)) {
    const auto& o = c->options;
    const auto g = kernels::conv2d_geom(1, a.C, a.H, a.W, o.out_channels(), o.kernel_size(), o.kernel_size(),
                                        o.stride(), o.padding());
    Act r{std::vector<real>(static_cast<size_t>(g.Co * g.Ho * g.Wo)), g.Co, g.Ho, g.Wo};
    kernels::conv2d_forward_ref(r.v.data(), a.v.data(), c->weight.data(), c->bias.defined() ? c->bias.data() : nullptr,
                                g);
    return r;
  }
  if (auto* c = dynamic_cast<const nn::ConvTranspose2d*>(&m)) {
    const auto& o = c->options;
    const auto g = kernels::conv_transpose2d_geom(1, a.C, a.H, a.W, o.out_channels(), o.kernel_size(),
                                                  o.kernel_size(), o.stride(), o.padding());
    Act r{std::vector<real>(static_cast<size_t>(g.Co * g.Ho * g.Wo)), g.Co, g.Ho, g.Wo};
    kernels::conv_transpose2d_forward_ref(r.v.data(), a.v.data(), c->weight.data(),
                                          c->bias.defined() ? c->bias.data() : nullptr, g);
    return r;
  }
  if (auto* p = dynamic_cast<const nn::MaxPool2d*>(&m)) {
    const int k = p->options.kernel_size(), s = p->options.stride() ? p->options.stride() : k;
    Act r{{}, a.C, (a.H - k) / s + 1, (a.W - k) / s + 1};
    r.v.resize(static_cast<size_t>(r.C * r.H * r.W));
    kernels::max_pool2d_forward_ref(r.v.data(), a.v.data(), 1, a.C, a.H, a.W, k, s);
    return r;
  }
  if (auto* l = dynamic_cast<const nn::Linear*>(&m)) {  // on the flattened activation
    Act r{std::vector<real>(static_cast<size_t>(l->options.out_features())), l->options.out_features(), 1, 1};
    kernels::linear_forward_ref(r.v.data(), a.v.data(), l->weight.data(), l->bias.defined() ? l->bias.data() : nullptr,
                                1, l->options.in_features(), l->options.out_features());
    return r;
  }
  if (dynamic_cast<const nn::ReLU*>(&m)) {
    Act r = a;
    relu_ref(r);
    return r;
  }
  if (dynamic_cast<const nn::Sequential*>(&m)) return apply_seq(m, a);
  throw std::logic_error("model_ref: no reference for module " + m.type());
}

// [C, L] -> [L, C]
std::vector<real> transposed(const std::vector<real>& v, index_t rows, index_t cols) {
  std::vector<real> t(v.size());
  for (index_t r = 0; r < rows; ++r)
    for (index_t c = 0; c < cols; ++c) t[static_cast<size_t>(c * rows + r)] = v[static_cast<size_t>(r * cols + c)];
  return t;
}

Act unet_ref(const nn::UNet& u, Act x) {
  std::vector<Act> skips;
  for (size_t i = 0; i < u.downs->size(); ++i) {
    x = apply((*u.downs)[i], x);
    skips.push_back(x);
    x = apply(*u.pool, x);
  }
  x = apply(*u.bottleneck, x);
  for (size_t i = 0; i < u.ups->size(); ++i) {
    Act up = apply((*u.ups)[i], x);
    const Act& s = skips[skips.size() - 1 - i];
    Act cat{up.v, up.C + s.C, up.H, up.W};
    cat.v.insert(cat.v.end(), s.v.begin(), s.v.end());  // channel concat [up, skip]
    x = apply((*u.up_convs)[i], cat);
  }
  return apply(*u.head, x);
}

void linear_ref(const nn::Linear& l, const real* x, real* y, index_t M) {
  kernels::linear_forward_ref(y, x, l.weight.data(), l.bias.defined() ? l.bias.data() : nullptr, M,
                              l.options.in_features(), l.options.out_features());
}

// One decoder step of the CAU predictor for batch 1: m [M], previous token, h [H] (updated) -> logp [V]
void cau_step_ref(const nn::CAUPredictor& m, const real* mt, int y_prev, std::vector<real>& h, real* logp) {
  const auto& o = m.options;
  const index_t M = o.m_dim, E = o.emb_dim, F = M + E, H = o.hidden, V = o.vocab;
  std::vector<real> z(static_cast<size_t>(F)), zf(static_cast<size_t>(F)), hn(static_cast<size_t>(H));
  std::copy(mt, mt + M, z.begin());
  const real* e = m.emb->weight.data() + static_cast<index_t>(y_prev) * E;
  std::copy(e, e + E, z.begin() + M);
  linear_ref(dynamic_cast<const nn::Linear&>((*m.fuse)[0]), z.data(), zf.data(), 1);
  for (real& v : zf) v = std::max(v, real(0));
  const auto& L = m.gru->layers.at(0);
  kernels::gru_forward_ref(hn.data(), nullptr, zf.data(), h.data(), L.w_ih.data(), L.w_hh.data(),
                           L.b_ih.defined() ? L.b_ih.data() : nullptr, L.b_hh.defined() ? L.b_hh.data() : nullptr, 1, 1,
                           F, H);
  h = hn;
  linear_ref(*m.out, h.data(), logp, 1);
  double mx = logp[0];
  for (index_t v = 1; v < V; ++v) mx = std::max(mx, double(logp[v]));
  double s = 0;
  for (index_t v = 0; v < V; ++v) s += std::exp(double(logp[v]) - mx);
  const double lse = mx + std::log(s);
  for (index_t v = 0; v < V; ++v) logp[v] = static_cast<real>(double(logp[v]) - lse);
}

std::vector<real> cau_encode_ref(const nn::CAUPredictor& m, const real* window) {
  const auto& o = m.options;
  Act a{std::vector<real>(window, window + index_t(o.in_channels) * o.window), o.in_channels, 1, o.window};
  a = apply(*m.enc->convs, a);
  return apply(*m.enc->mlp, Act{a.v, index_t(a.v.size()), 1, 1}).v;  // flatten -> Linear + ReLU
}

}  // namespace

std::vector<real> inpaint_forward_ref(const nn::InpaintNet& m, const std::vector<real>& x) {
  const auto& o = m.options;
  const index_t T = o.frames, P = o.params, F = o.feat, Fp = o.feat_pad, p = (Fp - F) / 2;
  Act h{transposed(x, T, P), P, 1, T};         // [P, T]
  h = apply(*m.frame_enc, h);                  // [F, T]
  const std::vector<real> tf = transposed(h.v, F, T);  // [T, F]
  Act img{std::vector<real>(static_cast<size_t>(T * Fp), real(0)), 1, T, Fp};
  for (index_t t = 0; t < T; ++t)
    std::copy(tf.begin() + t * F, tf.begin() + (t + 1) * F, img.v.begin() + t * Fp + p);
  img = unet_ref(*m.unet, img);                // [1, T, Fp]
  std::vector<real> crop(static_cast<size_t>(T * F));
  for (index_t t = 0; t < T; ++t)
    std::copy(img.v.begin() + t * Fp + p, img.v.begin() + t * Fp + p + F, crop.begin() + t * F);
  Act d{transposed(crop, T, F), F, 1, T};      // [F, T]
  d = apply(*m.frame_dec, d);                  // [P, T]
  return transposed(d.v, P, T);                // [T, P]
}

double inpaint_macs_per_sample(const nn::InpaintNetOptions& o) {
  const double T = o.frames, k = o.kernel, hd = o.hidden;
  double macs = 0;
  for (int side = 0; side < 2; ++side) {  // frame encoder P→hd…→F, decoder F→hd…→P
    const double a = side == 0 ? o.params : o.feat, b = side == 0 ? o.feat : o.params;
    macs += T * k * (a * hd + (o.frame_layers - 2) * hd * hd + hd * b);
  }
  const auto& c = o.unet_channels;
  const size_t n = c.size();
  std::vector<double> px(n + 1);
  for (size_t i = 0; i <= n; ++i) px[i] = double(o.frames) * o.feat_pad / std::pow(4.0, double(i));
  double cin = 1;
  for (size_t i = 0; i < n; ++i) {
    macs += px[i] * 9 * (cin * c[i] + double(c[i]) * c[i]);
    cin = c[i];
  }
  macs += px[n] * 9 * (cin * o.bottleneck + double(o.bottleneck) * o.bottleneck);
  double cd = o.bottleneck;
  for (size_t j = 0; j < n; ++j) {
    const size_t i = n - 1 - j;
    macs += px[i + 1] * cd * c[i] * 4;                            // ConvTranspose2d 2×2 s2
    macs += px[i] * 9 * (2.0 * c[i] * c[i] + double(c[i]) * c[i]);  // double_conv(2c → c → c)
    cd = c[i];
  }
  return macs + px[0] * c[0];  // head 1×1
}

std::vector<real> cau_forward_ref(const nn::CAUPredictor& m, const real* windows, const std::vector<int>& y_prev) {
  const auto& o = m.options;
  const index_t V = o.vocab, win = index_t(o.in_channels) * o.window;
  std::vector<real> h(static_cast<size_t>(o.hidden), real(0)), logp(y_prev.size() * static_cast<size_t>(V));
  for (size_t t = 0; t < y_prev.size(); ++t) {
    const std::vector<real> mt = cau_encode_ref(m, windows + static_cast<index_t>(t) * win);
    cau_step_ref(m, mt.data(), y_prev[t], h, logp.data() + t * V);
  }
  return logp;
}

void cau_greedy_ref(const nn::CAUPredictor& m, const real* windows, int T, std::vector<real>& logp,
                    std::vector<int>& tokens) {
  const auto& o = m.options;
  const index_t V = o.vocab, win = index_t(o.in_channels) * o.window;
  std::vector<real> h(static_cast<size_t>(o.hidden), real(0));
  logp.assign(static_cast<size_t>(T * V), 0);
  tokens.clear();
  int y = o.sod();
  for (int t = 0; t < T; ++t) {
    const std::vector<real> mt = cau_encode_ref(m, windows + t * win);
    real* lp = logp.data() + t * V;
    cau_step_ref(m, mt.data(), y, h, lp);
    y = static_cast<int>(std::max_element(lp, lp + V) - lp);
    tokens.push_back(y);
  }
}

double cau_macs_per_step(const nn::CAUPredictorOptions& o) {
  double macs = 0, L = o.window, cin = o.in_channels;
  for (int c : o.enc_channels) {
    L = std::floor((L + 2 * (o.kernel / 2) - o.kernel) / o.stride) + 1;
    macs += L * c * cin * o.kernel;
    cin = c;
  }
  const double F = o.m_dim + o.emb_dim;
  macs += cin * L * o.m_dim + F * F + 3.0 * o.hidden * (F + o.hidden) + double(o.hidden) * o.vocab;
  return macs;
}

}  // namespace choreo::bench
