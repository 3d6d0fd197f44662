// C3D reader (the C3D.org binary motion-capture format): header, parameter section and 3D point data.
// Only what marker capture needs: points are read, analog samples are skipped. Every count and offset
// taken from the file is checked against the file size before it is used; anything inconsistent
// throws std::runtime_error("<file>: <problem>").
//
// Dims: F = stored frames, P = points (markers). Coordinates are returned in millimetres whatever
// POINT:UNITS says (m, cm and mm are understood).
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace choreo::motion {

// One parameter of the parameter section, kept as raw little-endian bytes plus its type and dims.
struct C3dParameter {
  int type = 0;                 // -1 char, 1 byte, 2 int16, 4 float32 (the C3D codes)
  std::vector<int> dims;        // empty = scalar
  std::vector<std::uint8_t> data;
  int count() const;            // number of elements (product of dims; chars count one each)
  double number(int i = 0) const;             // element i as a number (int16, byte or float)
  std::vector<std::string> strings() const;   // char array dims [len, n...] -> n trimmed strings
};

struct C3dFile {
  std::string path;
  std::string processor;        // "Intel" (the only one read)
  int first_frame = 1;          // header's first frame number (frame 0 of `points` is this one)
  double rate_hz = 0;           // POINT:RATE (or the header rate)
  double scale = 0;             // POINT:SCALE; < 0 means float storage
  std::string units;            // POINT:UNITS as written ("mm")
  std::vector<std::string> labels;  // [P] POINT:LABELS (+LABELS2), trailing blanks trimmed
  int frames = 0;               // F
  // [F*P] positions in mm, row-major by frame; valid[f*P+p] is false where the residual was
  // negative (the point was not seen): such entries hold NaN.
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint8_t> valid;
  // All parameters by "GROUP:NAME" (upper case).
  std::map<std::string, C3dParameter> parameters;

  int point_count() const { return static_cast<int>(labels.size()); }
  const Eigen::Vector3f& at(int frame, int point) const { return points[static_cast<size_t>(frame) * labels.size() + point]; }
  bool seen(int frame, int point) const { return valid[static_cast<size_t>(frame) * labels.size() + point] != 0; }
};

// Reads a C3D file from disk or from memory (`name` is used in error messages only).
C3dFile read_c3d(const std::string& path);
C3dFile parse_c3d(const std::uint8_t* bytes, size_t size, const std::string& name);

}  // namespace choreo::motion
