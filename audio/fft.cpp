// Split-format radix-2 real FFT magnitudes (see fft.h).
#include "audio/fft.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace choreo::audio {
namespace {

// One run of h butterflies; restrict-qualified parameters let the compiler vectorise the loop.
void butterflies(float* __restrict ar, float* __restrict ai, float* __restrict br, float* __restrict bi,
                 const float* __restrict wr, const float* __restrict wi, int h) {
  for (int j = 0; j < h; ++j) {
    const float tr = wr[j] * br[j] - wi[j] * bi[j];
    const float ti = wr[j] * bi[j] + wi[j] * br[j];
    br[j] = ar[j] - tr;
    bi[j] = ai[j] - ti;
    ar[j] += tr;
    ai[j] += ti;
  }
}

// |X[k]| for k = 1 .. m-1 from the complex FFT Z (re, im) of the even/odd-interleaved real frame.
void split_magnitudes(const float* __restrict re, const float* __restrict im, const float* __restrict swr,
                      const float* __restrict swi, int m, float* __restrict mag) {
  for (int k = 1; k < m; ++k) {
    const float a = re[k], b = im[k], c = re[m - k], d = im[m - k];
    const float er = 0.5f * (a + c), ei = 0.5f * (b - d);
    const float orr = 0.5f * (b + d), oi = -0.5f * (a - c);
    const float xr = er + swr[k] * orr - swi[k] * oi;
    const float xi = ei + swr[k] * oi + swi[k] * orr;
    mag[k] = std::sqrt(xr * xr + xi * xi);
  }
}

}  // namespace

RealFftMagnitude::RealFftMagnitude(int n) : n_(n), m_(n / 2) {
  if (n < 8 || (n & (n - 1))) throw std::invalid_argument("fft: size must be a power of two >= 8, got " + std::to_string(n));
  int bits = 0;
  while ((1 << bits) < m_) ++bits;
  bitrev_.resize(size_t(m_));
  for (int i = 0; i < m_; ++i) {
    int r = 0;
    for (int b = 0; b < bits; ++b) r |= ((i >> b) & 1) << (bits - 1 - b);
    bitrev_[size_t(i)] = r;
  }
  tw_re_.assign(size_t(m_), 0.f);
  tw_im_.assign(size_t(m_), 0.f);
  for (int h = 1; h < m_; h *= 2)
    for (int j = 0; j < h; ++j) {
      const double a = -M_PI * j / h;
      tw_re_[size_t(h + j)] = float(std::cos(a));
      tw_im_[size_t(h + j)] = float(std::sin(a));
    }
  sp_re_.resize(size_t(m_));
  sp_im_.resize(size_t(m_));
  for (int k = 0; k < m_; ++k) {
    const double a = -2.0 * M_PI * k / n;
    sp_re_[size_t(k)] = float(std::cos(a));
    sp_im_[size_t(k)] = float(std::sin(a));
  }
  re_.resize(size_t(m_));
  im_.resize(size_t(m_));
}

void RealFftMagnitude::operator()(const float* x, float* mag) {
  float* __restrict re = re_.data();
  float* __restrict im = im_.data();
  const int m = m_;
  for (int i = 0; i < m; ++i) {  // z[i] = x[2i] + i x[2i+1], stored bit-reversed
    const int r = bitrev_[size_t(i)];
    re[r] = x[2 * i];
    im[r] = x[2 * i + 1];
  }
  // Stages h = 1 and 2 together (twiddles 1 and -i): one radix-4 pass over groups of four.
  for (int k = 0; k + 3 < m; k += 4) {
    const float r0 = re[k] + re[k + 1], i0 = im[k] + im[k + 1], r1 = re[k] - re[k + 1], i1 = im[k] - im[k + 1];
    const float r2 = re[k + 2] + re[k + 3], i2 = im[k + 2] + im[k + 3], r3 = re[k + 2] - re[k + 3], i3 = im[k + 2] - im[k + 3];
    re[k] = r0 + r2;
    im[k] = i0 + i2;
    re[k + 2] = r0 - r2;
    im[k + 2] = i0 - i2;
    re[k + 1] = r1 + i3;  // r1 + (-i)(r3 + i i3) = (r1 + i3) + i (i1 - r3)
    im[k + 1] = i1 - r3;
    re[k + 3] = r1 - i3;
    im[k + 3] = i1 + r3;
  }
  for (int h = 4; h < m; h *= 2) {
    const float* __restrict wr = &tw_re_[size_t(h)];
    const float* __restrict wi = &tw_im_[size_t(h)];
    for (int k = 0; k < m; k += 2 * h) butterflies(re + k, im + k, re + k + h, im + k + h, wr, wi, h);
  }
  // Split into the real signal's spectrum; bin 0 = Re Z0 + Im Z0.
  mag[0] = std::abs(re[0] + im[0]);
  split_magnitudes(re, im, sp_re_.data(), sp_im_.data(), m, mag);
}

}  // namespace choreo::audio
