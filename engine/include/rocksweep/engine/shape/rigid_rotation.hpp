#pragma once
// Rotation of a rigid body with a full inertia tensor (docs/POLYHEDRA.md §2).
//
// State: a unit quaternion q (body frame -> world) and the world angular momentum L; the body frame
// is the principal frame, so the inertia is the diagonal I = diag(I_x, I_y, I_z) there. A time step
// of a polyhedron is
//   L += dt/2 tau;  freeRotation(q, L, I, dt);  (forces and torques at the new pose);  L += dt/2 tau
// with velocity Verlet for the centre of mass alongside. freeRotation is the symmetric splitting of
// the free-body Hamiltonian H = sum_k L_k^2 / (2 I_k) into its three axis terms, each flowed exactly
// (a rotation about one body axis), in the order x(dt/2) y(dt/2) z(dt) y(dt/2) x(dt/2): the
// NO_SQUISH scheme of Miller, Eleftheriou, Pattnaik, Ndirango, Newns & Martyna, J. Chem. Phys. 116,
// 8649 (2002), after Dullweber, Leimkuhler & McLachlan, J. Chem. Phys. 107, 5840 (1997).
// It is symplectic and time-reversible, keeps world L exactly (it is not touched) and the energy
// to O(dt^2) with no drift. Spheres do not use it: their scalar inertia keeps the engine's omega path.
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rocksweep::engine::shape {

// Advances q by a torque-free rotation over dt (L_world fixed). principal_inertia > 0 componentwise
// (kg m^2 or per unit density alike: only ratios L/I matter). q stays normalised.
void freeRotation(Eigen::Quaterniond& q, const Eigen::Vector3d& angular_momentum_world, const Eigen::Vector3d& principal_inertia,
                  double dt);

// freeRotation of up to four bodies at once, bit for bit as one call each (faster: their chains
// of dependent operations overlap).
void freeRotations(std::span<Eigen::Quaterniond* const> q, std::span<const Eigen::Vector3d* const> angular_momentum_world,
                   std::span<const Eigen::Vector3d* const> principal_inertia, double dt);

// omega = R diag(1/I) R^T L.
inline Eigen::Vector3d angularVelocity(const Eigen::Quaterniond& q, const Eigen::Vector3d& angular_momentum_world,
                                       const Eigen::Vector3d& inv_principal_inertia) {
  return q * inv_principal_inertia.cwiseProduct(q.conjugate() * angular_momentum_world);
}

// World inverse inertia tensor R diag(1/I) R^T (for the effective mass of an eccentric contact).
inline Eigen::Matrix3d inverseInertiaWorld(const Eigen::Quaterniond& q, const Eigen::Vector3d& inv_principal_inertia) {
  const Eigen::Matrix3d r = q.toRotationMatrix();
  return r * inv_principal_inertia.asDiagonal() * r.transpose();
}

// Rotational kinetic energy 1/2 L . omega.
inline double rotationalEnergy(const Eigen::Quaterniond& q, const Eigen::Vector3d& angular_momentum_world,
                               const Eigen::Vector3d& inv_principal_inertia) {
  const Eigen::Vector3d lb = q.conjugate() * angular_momentum_world;
  return 0.5 * lb.dot(inv_principal_inertia.cwiseProduct(lb));
}

}  // namespace rocksweep::engine::shape
