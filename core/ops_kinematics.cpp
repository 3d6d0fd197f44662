// Forward kinematics of a kinematic tree as a differentiable op: joint positions from local joint
// rotations, a root position and fixed bone offsets (see ops.h). Each row n is its own chain, so
// rows run in parallel and every output comes from one row's loop (deterministic at any threads).
//
// Dims: N rows (frames × batch), J joints (parents[j] < j, parents[0] = −1), quaternions (w, x, y, z).
//
// Forward, per row:  q̂_j = q_j / |q_j|;  G_0 = q̂_0, P_0 = root;
//                    for j ≥ 1 with parent p:  P_j = P_p + rot(G_p, o_j),  G_j = G_p ⊗ q̂_j.
// rot(g, v) = v + 2w (u × v) + 2 u × (u × v) for g = (w, u): the rotation by a unit g, written as a
// polynomial so its derivative needs no unit-norm assumption.
// Backward, per row, joints in reverse order (children before their parents), from gP = dL/dP:
//   through P_j = P_p + rot(G_p, o_j):  gP_p += gP_j;
//     gw_p += 2 (u × o)·gP_j,   gu_p += 2w (o × gP_j) + 2 [gP_j (u·o) + o (u·gP_j) − 2 u (o·gP_j)];
//   through h = a ⊗ b (a = G_p, b = q̂_j), given gh = (gw, gu):
//     ga_w = gw b_w + gu·b_u,   ga_u = −gw b_u + b_w gu + b_u × gu,
//     gb_w = gw a_w + gu·a_u,   gb_u = −gw a_u + a_w gu + gu × a_u;
//   and go_j = rotᵀ(G_p)·gP_j = rot(conj(G_p), gP_j) (the polynomial's Jacobian in v, transposed);
//   at the root: gq̂_0 = gG_0, g_root = gP_0; then the normalisation: gq = (gq̂ − q̂ (q̂·gq̂)) / |q|.
// The offsets' gradient sums over the rows: each row writes its own slice of a scratch buffer and
// the slices are added in row order afterwards (the same bits at any thread count).
#include <array>
#include <cmath>

#include "core/autograd.h"
#include "core/ops.h"
#include "core/ops_util.h"

namespace choreo {

namespace {

constexpr int kMaxChainJoints = 256;  // per-row scratch lives on the stack

struct Quat {
  real w, x, y, z;
};
struct Vec3 {
  real x, y, z;
};
inline Vec3 cross(const Vec3& a, const Vec3& b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline real dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 axpy(real s, const Vec3& a, const Vec3& b) { return {s * a.x + b.x, s * a.y + b.y, s * a.z + b.z}; }
inline Vec3 vec(const Quat& q) { return {q.x, q.y, q.z}; }

inline Quat mul(const Quat& a, const Quat& b) {
  const Vec3 au = vec(a), bu = vec(b), c = cross(au, bu);
  return {a.w * b.w - dot(au, bu), a.w * b.x + b.w * a.x + c.x, a.w * b.y + b.w * a.y + c.y, a.w * b.z + b.w * a.z + c.z};
}

inline Vec3 rotate(const Quat& g, const Vec3& v) {
  const Vec3 u = vec(g), uv = cross(u, v), uuv = cross(u, uv);
  return {v.x + 2 * (g.w * uv.x + uuv.x), v.y + 2 * (g.w * uv.y + uuv.y), v.z + 2 * (g.w * uv.z + uuv.z)};
}

inline Quat load_quat(const real* p) { return {p[0], p[1], p[2], p[3]}; }

// q̂ and |q| of a stored quaternion.
inline Quat normalised(const real* p, real* norm) {
  *norm = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
  const real s = real(1) / *norm;
  return {p[0] * s, p[1] * s, p[2] * s, p[3] * s};
}

void check_chain(const Tensor& q, const Tensor& root, const Tensor& offsets, const std::vector<int>& parents) {
  const char* op = "forward_kinematics";
  detail::require(q.dim() >= 2 && q.size(-1) == 4, op, "local rotations need shape [..., J, 4], got " + q.shape().str());
  const index_t J = q.size(-2);
  detail::require(J >= 1 && J <= kMaxChainJoints, op, "between 1 and 256 joints, got " + std::to_string(J));
  detail::require(static_cast<index_t>(parents.size()) == J, op,
                  std::to_string(parents.size()) + " parents for " + std::to_string(J) + " joints");
  detail::require(parents[0] == -1, op, "joint 0 is the root (parent -1)");
  for (index_t j = 1; j < J; ++j)
    detail::require(parents[static_cast<size_t>(j)] >= 0 && parents[static_cast<size_t>(j)] < j, op,
                    "joint " + std::to_string(j) + "'s parent must come before it");
  detail::require(offsets.dim() == 2 && offsets.size(0) == J && offsets.size(1) == 3, op,
                  "offsets need shape [J, 3], got " + offsets.shape().str());
  detail::require(root.dim() == q.dim() - 1 && root.size(-1) == 3 && root.numel() / 3 == q.numel() / (4 * J), op,
                  "root positions need shape [..., 3] matching the rotations' rows, got " + root.shape().str());
}

}  // namespace

Tensor forward_kinematics(const Tensor& local_rot, const Tensor& root_pos, const Tensor& offsets,
                          const std::vector<int>& parents) {
  check_chain(local_rot, root_pos, offsets, parents);
  const index_t J = local_rot.size(-2), N = local_rot.numel() / (4 * J);
  Shape out_shape = local_rot.shape();
  out_shape.d[static_cast<size_t>(out_shape.ndim - 1)] = 3;
  Tensor out = Tensor::empty(out_shape);  // [..., J, 3]
  const real* q = local_rot.data();
  const real* r = root_pos.data();
  const real* o = offsets.data();
  real* P = out.data();
  const int* par = parents.data();
  detail::parallel_for(N * J > 4096, N, [&](index_t n) {
    std::array<Quat, kMaxChainJoints> G;  // [J] global rotations of this row
    real norm;
    G[0] = normalised(q + n * J * 4, &norm);
    real* Pn = P + n * J * 3;
    Pn[0] = r[n * 3], Pn[1] = r[n * 3 + 1], Pn[2] = r[n * 3 + 2];
    for (index_t j = 1; j < J; ++j) {
      const int p = par[j];
      const Vec3 d = rotate(G[static_cast<size_t>(p)], {o[j * 3], o[j * 3 + 1], o[j * 3 + 2]});
      Pn[j * 3] = Pn[p * 3] + d.x, Pn[j * 3 + 1] = Pn[p * 3 + 1] + d.y, Pn[j * 3 + 2] = Pn[p * 3 + 2] + d.z;
      G[static_cast<size_t>(j)] = mul(G[static_cast<size_t>(p)], normalised(q + (n * J + j) * 4, &norm));
    }
  });
  return record(out, "forward_kinematics", {local_rot, root_pos, offsets},
                [local_rot, root_pos, offsets, parents, J, N](TensorImpl& res) {
                  real* gq = grad_of(local_rot);
                  real* groot = grad_of(root_pos);
                  real* goff = grad_of(offsets);
                  Tensor goff_rows = goff ? Tensor::zeros({N, J, 3}) : Tensor();  // [N, J, 3] per-row parts
                  const real* gout = res.grad.data();
                  const real* q = local_rot.data();
                  const real* o = offsets.data();
                  const int* par = parents.data();
                  detail::parallel_for(N * J > 4096, N, [&](index_t n) {
                    std::array<Quat, kMaxChainJoints> G, qn, gG;  // [J] each
                    std::array<real, kMaxChainJoints> norm;
                    std::array<Vec3, kMaxChainJoints> gP;
                    for (index_t j = 0; j < J; ++j) {
                      qn[static_cast<size_t>(j)] = normalised(q + (n * J + j) * 4, &norm[static_cast<size_t>(j)]);
                      G[static_cast<size_t>(j)] = j == 0 ? qn[0] : mul(G[static_cast<size_t>(par[j])], qn[static_cast<size_t>(j)]);
                      const real* g = gout + (n * J + j) * 3;
                      gP[static_cast<size_t>(j)] = {g[0], g[1], g[2]};
                      gG[static_cast<size_t>(j)] = {0, 0, 0, 0};
                    }
                    for (index_t j = J - 1; j >= 1; --j) {
                      const size_t js = static_cast<size_t>(j), p = static_cast<size_t>(par[j]);
                      const Quat& a = G[p];
                      const Quat& b = qn[js];
                      const Vec3 au = vec(a), bu = vec(b);
                      // P_j = P_p + rot(G_p, o_j)
                      const Vec3 off = {o[j * 3], o[j * 3 + 1], o[j * 3 + 2]};
                      const Vec3& g = gP[js];
                      gP[p] = axpy(1, g, gP[p]);
                      if (goff) {
                        const Vec3 d = rotate({a.w, -a.x, -a.y, -a.z}, g);
                        real* go = goff_rows.data() + (n * J + j) * 3;
                        go[0] = d.x, go[1] = d.y, go[2] = d.z;
                      }
                      const real gw_rot = 2 * dot(cross(au, off), g);
                      const Vec3 t1 = cross(off, g);
                      const real uo = dot(au, off), ug = dot(au, g), og = dot(off, g);
                      const Vec3 gu_rot = {2 * (a.w * t1.x + g.x * uo + off.x * ug - 2 * au.x * og),
                                           2 * (a.w * t1.y + g.y * uo + off.y * ug - 2 * au.y * og),
                                           2 * (a.w * t1.z + g.z * uo + off.z * ug - 2 * au.z * og)};
                      // G_j = G_p ⊗ q̂_j
                      const Quat& gh = gG[js];
                      const Vec3 ghu = vec(gh);
                      const Vec3 bxg = cross(bu, ghu), gxa = cross(ghu, au);
                      gG[p].w += gh.w * b.w + dot(ghu, bu) + gw_rot;
                      gG[p].x += -gh.w * bu.x + b.w * ghu.x + bxg.x + gu_rot.x;
                      gG[p].y += -gh.w * bu.y + b.w * ghu.y + bxg.y + gu_rot.y;
                      gG[p].z += -gh.w * bu.z + b.w * ghu.z + bxg.z + gu_rot.z;
                      // gq̂_j, kept in gG[j] (no longer needed as G_j's gradient)
                      gG[js] = {gh.w * a.w + dot(ghu, au), -gh.w * au.x + a.w * ghu.x + gxa.x,
                                -gh.w * au.y + a.w * ghu.y + gxa.y, -gh.w * au.z + a.w * ghu.z + gxa.z};
                    }
                    if (groot) {
                      real* gr = groot + n * 3;
                      gr[0] += gP[0].x, gr[1] += gP[0].y, gr[2] += gP[0].z;
                    }
                    if (gq) {
                      for (index_t j = 0; j < J; ++j) {
                        const size_t js = static_cast<size_t>(j);
                        const Quat& u = qn[js];
                        const Quat& d = gG[js];  // gq̂_j (for the root, gG_0 is gq̂_0 itself)
                        const real proj = u.w * d.w + u.x * d.x + u.y * d.y + u.z * d.z;
                        const real s = real(1) / norm[js];
                        real* gj = gq + (n * J + j) * 4;
                        gj[0] += (d.w - u.w * proj) * s, gj[1] += (d.x - u.x * proj) * s;
                        gj[2] += (d.y - u.y * proj) * s, gj[3] += (d.z - u.z * proj) * s;
                      }
                    }
                  });
                  if (goff)
                    for (index_t n = 0; n < N; ++n)
                      for (index_t k = 0; k < J * 3; ++k) goff[k] += goff_rows.data()[n * J * 3 + k];
                });
}

}  // namespace choreo
