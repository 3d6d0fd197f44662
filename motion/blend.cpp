// Linear blending of a transition gap: see blend.h.
#include "motion/blend.h"

#include <stdexcept>

#include "motion/quat.h"

namespace choreo::motion {

void blend_linear(Motion& m, int start, int len) {
  if (len <= 0) return;
  if (start < 1 || start + len >= m.frames()) throw std::invalid_argument("blend_linear: the gap needs a pose on each side");
  const int a = start - 1, b = start + len;
  for (int i = 0; i < len; ++i) {
    const double t = (i + 1.0) / (len + 1.0);
    const int f = start + i;
    m.root_pos[static_cast<size_t>(f)] = (1 - t) * m.root_pos[static_cast<size_t>(a)] + t * m.root_pos[static_cast<size_t>(b)];
    for (int j = 0; j < m.joints(); ++j) m.q(f, j) = align_sign(slerp(m.q(a, j), m.q(b, j), t), m.q(f - 1, j));
  }
  for (int j = 0; j < m.joints(); ++j) m.q(b, j) = align_sign(m.q(b, j), m.q(b - 1, j));
}

}  // namespace choreo::motion
