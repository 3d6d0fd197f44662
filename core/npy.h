// NumPy .npy files (format versions 1.0, 2.0 and 3.0): read a little-endian float32 or float64 array
// in C order into a float tensor. Other dtypes, Fortran order and big-endian data are refused.
// Every problem (missing file, bad magic, a header that does not parse, a size that does not match
// the shape) is one std::runtime_error "<path>: <problem>".
#pragma once
#include <string>

#include "core/tensor.h"

namespace choreo {

// Parsed header of a .npy file.
struct NpyHeader {
  std::string descr;         // "<f4" or "<f8"
  std::vector<index_t> shape;  // () for a scalar
  size_t data_offset = 0;    // bytes before the data
};

// Parses the header of a .npy file's bytes; throws naming `path`.
NpyHeader parse_npy_header(const std::string& bytes, const std::string& path);

// Reads a float32/float64 .npy into a tensor of its shape (at most 4 dims; a scalar becomes [1]),
// converting float64 to real.
Tensor read_npy(const std::string& path);

}  // namespace choreo
