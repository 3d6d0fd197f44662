// Where an MP3's music starts, for comparing times measured on two decodings of it. An MP3 encoder
// writes an Info/Xing frame first (silence to a plain decoder) and delays the music by its encoder
// delay, and every layer-3 decoder adds 529 samples of its own. A gapless decoder (mpg123, which
// libsndfile uses, and browsers) reads the LAME/Lavc tag in the Info frame and drops all of that,
// so its sample 0 is the music's first sample; a plain decoder (libmad, as in `sox song.mp3
// song.wav`) keeps it. Times measured on a plain decoding are therefore later by
// mp3_plain_decoder_lead(path) seconds.
#pragma once
#include <string>

namespace choreo::audio {

// The lead in seconds of a plain decoding over a gapless one: (samples of the Info/Xing frame +
// encoder delay + 529) / sample rate when the first frame carries a gapless tag, else 0 (nothing is
// dropped). 0 for a file that is not MP3. Throws naming the file if it cannot be read.
double mp3_plain_decoder_lead(const std::string& path);

}  // namespace choreo::audio
