// Short-time Fourier transform magnitudes (fft.h for power-of-two frames, KissFFT's real FFT for
// other even sizes), and a per-song cache of
// log-filterbank spectrograms computed from them.
//
// Frames are centred (madmom's convention): frame k is centred on sample floor(k * sample_rate / fps),
// samples outside the signal are zeros, and there are ceil(n * fps / sample_rate) frames. Each frame
// is multiplied by a symmetric Hann window (sum = frame_size/2, no normalisation, so a full-scale sine
// peaks at about frame_size/4) before the FFT. Bins 0 .. frame_size/2 - 1 are kept (the Nyquist bin is
// dropped, as madmom does); bin b is at b * sample_rate / frame_size Hz.
// All-zero frames skip the FFT (an hour of digital silence costs little).
//
// The full magnitude spectrogram of a 3-minute song at 100 fps is ~90 MB for 2048-sample frames;
// writing (and page-faulting) that much memory cost more than the FFTs themselves, so the pipeline
// streams: each frame's magnitudes go straight into the filterbanks that need them and only the
// band values ([frames][bands], ~100 bands) are kept.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <tuple>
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

// Calls on_frame(k, mag) for every frame k that is not all zeros, in order; mag: [frame_size/2].
// (All-zero frames are skipped: their magnitudes are zero.)
void for_each_stft_frame(const float* x, size_t n, int sample_rate, int frame_size, int fps,
                         const std::function<void(int frame, const float* mag)>& on_frame);

// x: [n] samples at sample_rate -> |STFT| [num_frames][frame_size/2]. frame_size even, fps integer.
Spectrogram stft_magnitude(const float* x, size_t n, int sample_rate, int frame_size, int fps);

struct FilterbankOptions;  // filterbank.h

// Memoises log10(1 + x) filterbank spectrograms of one signal, keyed by (frame size, filterbank).
// Everything requested with want() before the first bands() of a frame size is computed in one
// STFT pass (the onset and beat activations share the 2048-sample pass); a later request for the
// same frame size costs another pass. Not thread-safe: one cache per song (songs run in parallel).
class SpectrumCache {
 public:
  SpectrumCache(const float* x, size_t n, int sample_rate, int fps);
  ~SpectrumCache();
  void want(int frame_size, const FilterbankOptions& fb);
  // -> [frames][bands] log10(1 + filterbank(|STFT|)).
  const Spectrogram& bands(int frame_size, const FilterbankOptions& fb);
  int sample_rate() const { return sr_; }
  int fps() const { return fps_; }
  size_t size() const { return n_; }
  const float* samples() const { return x_; }

 private:
  using Key = std::tuple<int, int, double, double, double, bool>;  // frame size + FilterbankOptions
  static Key key(int frame_size, const FilterbankOptions& fb);
  void compute_pending(int frame_size);
  const float* x_;
  size_t n_;
  int sr_, fps_;
  std::map<Key, std::unique_ptr<Spectrogram>> done_;
  std::map<Key, int> pending_;  // requested, not computed yet (value unused)
};

}  // namespace choreo::audio
