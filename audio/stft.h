// Short-time Fourier transform magnitudes with KissFFT's real FFT.
//
// Frames are centred (madmom's convention): frame k is centred on sample floor(k * sample_rate / fps),
// samples outside the signal are zeros, and there are ceil(n * fps / sample_rate) frames. Each frame
// is multiplied by a symmetric Hann window (sum = frame_size/2, no normalisation, so a full-scale sine
// peaks at about frame_size/4) before the FFT. Bins 0 .. frame_size/2 - 1 are kept (the Nyquist bin is
// dropped, as madmom does); bin b is at b * sample_rate / frame_size Hz.
// All-zero frames skip the FFT (an hour of digital silence costs little).
#pragma once
#include <map>
#include <memory>
#include <vector>

namespace choreo::audio {

// A magnitude spectrogram: frames x bins, row-major.
struct Spectrogram {
  int frames = 0, bins = 0;
  double fps = 0;            // frames per second
  double bin_hz = 0;         // Hz per bin
  std::vector<float> data;   // [frames][bins]
  const float* row(int f) const { return data.data() + size_t(f) * size_t(bins); }
  float* row(int f) { return data.data() + size_t(f) * size_t(bins); }
};

// Number of centred frames for n samples: ceil(n * fps / sample_rate).
int num_frames(size_t n, int sample_rate, int fps);

// x: [n] samples at sample_rate -> |STFT| [num_frames][frame_size/2]. frame_size even, fps integer.
Spectrogram stft_magnitude(const float* x, size_t n, int sample_rate, int frame_size, int fps);

// Memoises spectrograms of one signal by frame size, so the onset and beat activations share the
// 2048-sample STFT. Not thread-safe: one cache per song (songs are processed in parallel).
class SpectrumCache {
 public:
  SpectrumCache(const float* x, size_t n, int sample_rate, int fps) : x_(x), n_(n), sr_(sample_rate), fps_(fps) {}
  const Spectrogram& get(int frame_size);
  int sample_rate() const { return sr_; }
  int fps() const { return fps_; }
  size_t size() const { return n_; }
  const float* samples() const { return x_; }

 private:
  const float* x_;
  size_t n_;
  int sr_, fps_;
  std::map<int, std::unique_ptr<Spectrogram>> cache_;
};

}  // namespace choreo::audio
