// Magnitude spectrum of a real frame whose size is a power of two: a split-format radix-2 FFT
// (real and imaginary parts in separate arrays, so the long butterfly loops vectorise), about 3x
// faster than KissFFT's scalar real FFT at the sizes the front-end uses (1024, 2048, 8192).
//
// The N-point real FFT runs as an N/2-point complex FFT of z[m] = x[2m] + i x[2m+1] followed by the
// usual split: X[k] = (Z[k] + conj Z[N/2-k]) / 2 - i e^(-2 pi i k / N) (Z[k] - conj Z[N/2-k]) / 2.
// Twiddles are computed in double once per size. Deterministic: a fixed sequence of float
// operations, no threading.
#pragma once
#include <vector>

namespace choreo::audio {

class RealFftMagnitude {
 public:
  explicit RealFftMagnitude(int n);  // n: a power of two >= 8
  int size() const { return n_; }
  // x: [n] -> mag: [n/2] |X[k]| for k = 0 .. n/2 - 1 (the Nyquist bin is not returned).
  void operator()(const float* x, float* mag);

 private:
  int n_, m_;                          // frame size, complex FFT size n/2
  std::vector<int> bitrev_;            // [m] bit-reversed index
  std::vector<float> tw_re_, tw_im_;   // [m] stage twiddles: entry h + j = e^(-2 pi i j / (2h)), j < h
  std::vector<float> sp_re_, sp_im_;   // [m] split twiddles e^(-2 pi i k / n)
  std::vector<float> re_, im_;         // [m] work arrays
};

}  // namespace choreo::audio
