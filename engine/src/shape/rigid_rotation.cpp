#include <rocksweep/engine/shape/rigid_rotation.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

namespace rocksweep::engine::shape {
namespace {

// sin and cos of x. A body turns by a few 1e-5 rad per step, so below 0.01 rad the Taylor series
// serves (truncated after x^7 and x^8: below 3e-22 relative, under the rounding of either form);
// libm's sincos was 11 % of a cube job's profile.
inline void sinCos(double x, double& s, double& c) {
  if (std::abs(x) < 1e-2) {
    const double x2 = x * x;
    s = x * (1.0 - x2 * (1.0 / 6.0) * (1.0 - x2 * (1.0 / 20.0) * (1.0 - x2 * (1.0 / 42.0))));
    c = 1.0 - x2 * 0.5 * (1.0 - x2 * (1.0 / 12.0) * (1.0 - x2 * (1.0 / 30.0) * (1.0 - x2 * (1.0 / 56.0))));
  } else {
    s = std::sin(x);
    c = std::cos(x);
  }
}

// Exact flow of H_k = L_k^2 / (2 I_k) for time h: the body turns about its axis k by
// phi = h L_k / I_k, so its body-frame angular momentum turns by -phi (world L is unchanged).
// One sine and cosine of phi / 2 give both the quaternion's turn and, by the double angle, L's.
// (inv_inertia_k = 1 / I_k: the flows run one after another, each on the last one's L, so a
// division in each would sit on that chain.)
inline void axisFlow(Eigen::Quaterniond& q, Eigen::Vector3d& lb, int k, double inv_inertia_k, double h) {
  double s2, c2;
  sinCos(0.5 * h * lb[k] * inv_inertia_k, s2, c2);
  const double s = 2.0 * s2 * c2, c = (c2 - s2) * (c2 + s2);
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  const double li = lb[i], lj = lb[j];
  lb[i] = c * li + s * lj;
  lb[j] = -s * li + c * lj;
  // q * (c2, s2 e_k), written out: the turn has one vector component.
  const double w = q.w();
  const Eigen::Vector3d v = q.vec();
  Eigen::Vector3d vn = c2 * v;
  vn[k] += s2 * w;
  vn[i] += s2 * v[j];  // s2 (v x e_k)
  vn[j] -= s2 * v[i];
  q.w() = c2 * w - s2 * v[k];
  q.vec() = vn;
}

}  // namespace

void freeRotations(std::span<Eigen::Quaterniond* const> q, std::span<const Eigen::Vector3d* const> angular_momentum_world,
                   std::span<const Eigen::Vector3d* const> principal_inertia, double dt) {
  // The bodies' flows alternate, so that their chains of dependent operations overlap; each body's
  // operations are freeRotation's.
  constexpr std::size_t kMax = 4;
  const std::size_t n = std::min(q.size(), kMax);
  Eigen::Vector3d lb[kMax], inv[kMax];
  for (std::size_t b = 0; b < n; ++b) {
    lb[b] = q[b]->conjugate() * *angular_momentum_world[b];
    inv[b] = principal_inertia[b]->cwiseInverse();
  }
  const double h = 0.5 * dt;
  for (const auto& [k, t] : {std::pair{0, h}, std::pair{1, h}, std::pair{2, dt}, std::pair{1, h}, std::pair{0, h}})
    for (std::size_t b = 0; b < n; ++b) axisFlow(*q[b], lb[b], k, inv[b][k], t);
  for (std::size_t b = 0; b < n; ++b) q[b]->normalize();
}

void freeRotation(Eigen::Quaterniond& q, const Eigen::Vector3d& angular_momentum_world, const Eigen::Vector3d& principal_inertia,
                  double dt) {
  Eigen::Vector3d lb = q.conjugate() * angular_momentum_world;
  const Eigen::Vector3d inv = principal_inertia.cwiseInverse();
  const double h = 0.5 * dt;
  axisFlow(q, lb, 0, inv.x(), h);
  axisFlow(q, lb, 1, inv.y(), h);
  axisFlow(q, lb, 2, inv.z(), dt);
  axisFlow(q, lb, 1, inv.y(), h);
  axisFlow(q, lb, 0, inv.x(), h);
  q.normalize();
}

}  // namespace rocksweep::engine::shape
