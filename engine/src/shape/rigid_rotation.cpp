#include <rocksweep/engine/shape/rigid_rotation.hpp>

#include <cmath>

namespace rocksweep::engine::shape {
namespace {

// Exact flow of H_k = L_k^2 / (2 I_k) for time h: the body turns about its axis k by
// phi = h L_k / I_k, so its body-frame angular momentum turns by -phi (world L is unchanged).
inline void axisFlow(Eigen::Quaterniond& q, Eigen::Vector3d& lb, int k, double inertia_k, double h) {
  const double phi = h * lb[k] / inertia_k;
  const double c = std::cos(phi), s = std::sin(phi);
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  const double li = lb[i], lj = lb[j];
  lb[i] = c * li + s * lj;
  lb[j] = -s * li + c * lj;
  Eigen::Quaterniond turn(std::cos(0.5 * phi), 0.0, 0.0, 0.0);
  turn.vec()[k] = std::sin(0.5 * phi);
  q = q * turn;
}

}  // namespace

void freeRotation(Eigen::Quaterniond& q, const Eigen::Vector3d& angular_momentum_world, const Eigen::Vector3d& principal_inertia,
                  double dt) {
  Eigen::Vector3d lb = q.conjugate() * angular_momentum_world;
  const double h = 0.5 * dt;
  axisFlow(q, lb, 0, principal_inertia.x(), h);
  axisFlow(q, lb, 1, principal_inertia.y(), h);
  axisFlow(q, lb, 2, principal_inertia.z(), dt);
  axisFlow(q, lb, 1, principal_inertia.y(), h);
  axisFlow(q, lb, 0, principal_inertia.x(), h);
  q.normalize();
}

}  // namespace rocksweep::engine::shape
