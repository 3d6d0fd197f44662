// Short-FIR integer decimation (see decimate.h).
#include "audio/decimate.h"

#include <cmath>
#include <stdexcept>

#include "audio/fixed_order_dot.h"
#include "audio/kaiser.h"

namespace choreo::audio {

std::vector<float> decimate(const std::vector<float>& x, int rate, int factor, double pass_hz) {
  if (factor < 1) throw std::invalid_argument("decimate: factor must be >= 1");
  if (factor == 1) return x;
  const double new_rate = double(rate) / factor;
  const double stop_hz = new_rate - pass_hz;  // lowest frequency that aliases onto pass_hz
  if (stop_hz <= pass_hz) throw std::invalid_argument("decimate: pass band too wide for this factor");
  const double atten = 80.0;
  const double beta = kaiser_beta_for_attenuation(atten);
  const double dw = (stop_hz - pass_hz) / rate;                  // transition width, cycles/sample
  const int half = int(std::ceil((atten - 7.95) / (14.36 * dw) / 2.0)) + 1;  // taps each side
  const double fc = 0.5 * (pass_hz + stop_hz) / rate;
  std::vector<float> h(static_cast<size_t>(2 * half + 1));  // [2*half+1] symmetric kernel
  double sum = 0;
  for (int k = -half; k <= half; ++k) sum += h[size_t(k + half)] = float(windowed_sinc(k, fc, half + 1, beta));
  for (float& v : h) v = float(v / sum);  // exact unit DC gain
  const long n = long(x.size());
  const long m_out = (n + factor - 1) / factor;
  std::vector<float> y(static_cast<size_t>(m_out));
  for (long m = 0; m < m_out; ++m) {
    const long c = m * factor;
    float acc = 0.f;
    if (c - half >= 0 && c + half < n) {
      acc = fixed_order_dot(h.data(), &x[size_t(c - half)], h.size());
    } else {
      for (int k = -half; k <= half; ++k) {
        const long i = c + k;
        if (i >= 0 && i < n) acc += h[size_t(k + half)] * x[size_t(i)];
      }
    }
    y[size_t(m)] = acc;
  }
  return y;
}

}  // namespace choreo::audio
