// Kaiser window and windowed-sinc kernel (see kaiser.h).
#include "audio/kaiser.h"

#include <cmath>

namespace choreo::audio {

double bessel_i0(double x) {
  // I0(x) = sum_k ((x/2)^k / k!)^2
  const double y = 0.25 * x * x;
  double term = 1.0, sum = 1.0;
  for (int k = 1; k < 200; ++k) {
    term *= y / (double(k) * double(k));
    sum += term;
    if (term < 1e-17 * sum) break;
  }
  return sum;
}

double kaiser(double t, double beta) {
  if (t < -1.0 || t > 1.0) return 0.0;
  return bessel_i0(beta * std::sqrt(1.0 - t * t)) / bessel_i0(beta);
}

double windowed_sinc(double t, double fc, double half_width, double beta) {
  const double x = 2.0 * fc * t;
  const double sinc = std::abs(x) < 1e-12 ? 1.0 : std::sin(M_PI * x) / (M_PI * x);
  return 2.0 * fc * sinc * kaiser(t / half_width, beta);
}

double kaiser_beta_for_attenuation(double a) {
  if (a > 50.0) return 0.1102 * (a - 8.7);
  if (a >= 21.0) return 0.5842 * std::pow(a - 21.0, 0.4) + 0.07886 * (a - 21.0);
  return 0.0;
}

}  // namespace choreo::audio
