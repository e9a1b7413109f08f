#pragma once
// The motion an event's fragments start with (docs/MODEL.md §6): the parent's rigid-body motion,
// so that linear and angular momentum of parent = fragments + fines.
#include <vector>

#include <Eigen/Core>

namespace rocksweep::engine::breakage {

struct ReleaseBody {
  double mass_kg = 0.0;
  Eigen::Vector3d offset_m{0, 0, 0};    // cell centroid - parent centre (first moments sum to 0)
  Eigen::Vector3d position_m{0, 0, 0};  // where the body is inserted (a proxy may be pushed out)
  double inertia_kg_m2 = 0.0;           // scalar moment of inertia of the body (> 0)
};

struct ReleaseInput {
  double parent_mass_kg = 0.0;
  Eigen::Vector3d parent_position_m{0, 0, 0};
  Eigen::Vector3d velocity_m_s{0, 0, 0};
  Eigen::Vector3d spin_rad_s{0, 0, 0};
  double parent_inertia_kg_m2 = 0.0;  // scalar (a sphere or a proxy)
  // A polyhedral parent's world inertia tensor (replaces the scalar in L = I w and the energy).
  const Eigen::Matrix3d* parent_inertia_tensor = nullptr;
  double fines_mass_kg = 0.0;    // mass that leaves the dynamics at the parent's centre
  double velocity_factor = 1.0;  // breakage.fragment_velocity_factor
  std::vector<ReleaseBody> bodies;
};

struct Release {
  std::vector<Eigen::Vector3d> velocity_m_s, spin_rad_s;
  // What the fines carry away: their share of the rigid-body motion at the parent's centre.
  Eigen::Vector3d fines_momentum_kg_m_s{0, 0, 0};
  Eigen::Vector3d fines_angular_momentum_kg_m2_s{0, 0, 0};  // about the world origin
  double fines_kinetic_J = 0.0;
  // Kinetic energy of the parent not carried by fines or fragments at factor 1: the proxies'
  // scalar inertia differs from the cells' tensors and push-outs move them (< 0: energy created).
  double proxy_spin_J = 0.0;
  double velocity_factor_J = 0.0;  // (1 - f^2) of the fragments' kinetic energy at factor 1
};

// Fragment k moves with f (v + w x c_k) and spins with f w + dw, dw common to all fragments and
// chosen so that sum_k [m_k (x_k - x_p) x v_k + J_k w_k] + L_fines = f (J_p w - L_fines) + L_fines
// about the parent's centre (exact angular momentum for f = 1); the fines take m_f/M of the
// parent's spin angular momentum. Linear momentum: sum m_k v_k + m_f v = f M v + (1 - f) m_f v.
Release releaseFragments(const ReleaseInput& in);

}  // namespace rocksweep::engine::breakage
