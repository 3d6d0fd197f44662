// Kaiser-windowed sinc kernels: the one low-pass design shared by the resampler (resample.h) and the
// chroma decimator (decimate.h). Kaiser's window trades main-lobe width for side-lobe height through
// one parameter (beta), which makes the stop-band attenuation a design choice rather than an accident.
#pragma once

namespace choreo::audio {

// Modified Bessel function of the first kind, order 0 (power series; converges fast for |x| < 50).
double bessel_i0(double x);

// Kaiser window at t in [-1, 1] (0 outside), normalised so w(0) = 1.
double kaiser(double t, double beta);

// Windowed-sinc low-pass impulse response at time t (in input samples):
//   h(t) = 2 fc sinc(2 fc t) * kaiser(t / half_width)
// fc: cut-off in cycles per input sample (0 < fc <= 0.5); half_width: kernel support in samples.
// Unit DC gain when summed over integer t (approximately, for half_width >> 1/fc).
double windowed_sinc(double t, double fc, double half_width, double beta);

// Kaiser's empirical rule: beta giving about `atten_db` dB of stop-band attenuation.
double kaiser_beta_for_attenuation(double atten_db);

}  // namespace choreo::audio
