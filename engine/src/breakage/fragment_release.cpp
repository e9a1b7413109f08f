#include <rocksweep/engine/breakage/fragment_release.hpp>

#include <Eigen/Geometry>

namespace rocksweep::engine::breakage {
namespace {

struct Motion {
  std::vector<Eigen::Vector3d> v, w;
  double kinetic_J = 0.0;
};

Motion motionAt(const ReleaseInput& in, double f, const Eigen::Vector3d& fines_spin_L) {
  Motion out;
  const Eigen::Vector3d& v = in.velocity_m_s;
  const Eigen::Vector3d& w = in.spin_rad_s;
  Eigen::Vector3d orbital = Eigen::Vector3d::Zero();
  double spin_inertia = 0.0;
  for (const ReleaseBody& b : in.bodies) {
    const Eigen::Vector3d vk = f * (v + w.cross(b.offset_m));
    out.v.push_back(vk);
    orbital += b.mass_kg * (b.position_m - in.parent_position_m).cross(vk);
    spin_inertia += b.inertia_kg_m2;
  }
  const Eigen::Vector3d spin_L =
      in.parent_inertia_tensor ? Eigen::Vector3d(*in.parent_inertia_tensor * w) : Eigen::Vector3d(in.parent_inertia_kg_m2 * w);
  const Eigen::Vector3d target = f * (spin_L - fines_spin_L) - orbital;
  const Eigen::Vector3d dw =
      spin_inertia > 0.0 ? Eigen::Vector3d((target - spin_inertia * f * w) / spin_inertia) : Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < in.bodies.size(); ++k) {
    out.w.push_back(f * w + dw);
    out.kinetic_J +=
        0.5 * in.bodies[k].mass_kg * out.v[k].squaredNorm() + 0.5 * in.bodies[k].inertia_kg_m2 * out.w[k].squaredNorm();
  }
  return out;
}

}  // namespace

Release releaseFragments(const ReleaseInput& in) {
  Release r;
  const Eigen::Vector3d& v = in.velocity_m_s;
  const Eigen::Vector3d& w = in.spin_rad_s;
  const double share = in.parent_mass_kg > 0.0 ? in.fines_mass_kg / in.parent_mass_kg : 0.0;
  const Eigen::Vector3d fines_spin_L = in.parent_inertia_tensor ? Eigen::Vector3d(share * (*in.parent_inertia_tensor * w))
                                                                : Eigen::Vector3d(share * in.parent_inertia_kg_m2 * w);
  r.fines_momentum_kg_m_s = in.fines_mass_kg * v;
  r.fines_angular_momentum_kg_m2_s = in.parent_position_m.cross(r.fines_momentum_kg_m_s) + fines_spin_L;
  double spin_energy = 0.5 * in.parent_inertia_kg_m2 * w.squaredNorm();
  if (in.parent_inertia_tensor) spin_energy = 0.5 * w.dot(*in.parent_inertia_tensor * w);
  r.fines_kinetic_J = in.parent_inertia_tensor
                          ? 0.5 * in.fines_mass_kg * v.squaredNorm() + share * spin_energy
                          : 0.5 * in.fines_mass_kg * v.squaredNorm() + 0.5 * share * in.parent_inertia_kg_m2 * w.squaredNorm();
  const double parent_kinetic_J = 0.5 * in.parent_mass_kg * v.squaredNorm() + spin_energy;
  const Motion rigid = motionAt(in, 1.0, fines_spin_L);
  r.proxy_spin_J = parent_kinetic_J - r.fines_kinetic_J - rigid.kinetic_J;
  if (in.velocity_factor == 1.0) {
    r.velocity_m_s = rigid.v;
    r.spin_rad_s = rigid.w;
    return r;
  }
  Motion scaled = motionAt(in, in.velocity_factor, fines_spin_L);
  r.velocity_factor_J = rigid.kinetic_J - scaled.kinetic_J;
  r.velocity_m_s = std::move(scaled.v);
  r.spin_rad_s = std::move(scaled.w);
  return r;
}

}  // namespace rocksweep::engine::breakage
