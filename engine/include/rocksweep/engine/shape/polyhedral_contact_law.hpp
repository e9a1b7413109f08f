#pragma once
// Contact law for polyhedra (docs/POLYHEDRA.md §4): Hertz with an equivalent radius, the
// engine's restitution damping and Coulomb friction with history. Between two polyhedra the
// depth is the overlap's volume depth h = 2 V / |S| and the elastic force and torque are the exact
// gradient of U = (8/15) E* sqrt(R*) h^{5/2} (energy-conserving, after Feng, Han & Owen 2012);
// with a sphere or the ground, the depths of the Hertz points below:
//
//   F_n = (4/3) E* sqrt(R*) delta^{3/2} - c_n v_n,  c_n = 2 sqrt(5/6) |beta| sqrt(S_n m_eff),
//   S_n = 2 E* sqrt(R* delta),  1/m_eff = 1/m_A + 1/m_B + sum_i (r_i x n) . I_i^-1 (r_i x n),
// with delta, n and the point from the narrow phase, R* from the equal-volume radii and beta from
// the restitution (PairCoefficients, the same calibration as the sphere law). This is the
// "maximum overlap distance" Hertz model of the Rocky DEM Technical Manual (ESSS/Ansys, §2.1),
// with the overlap's vector area for the normal; the rotational terms in m_eff make e the normal
// restitution of the contact point for eccentric impacts (rigid-body impact theory, e.g.
// Stronge, Impact Mechanics, 2000), and for a central impact e does not depend on the speed
// (Tsuji, Tanaka & Ishida 1992; Antypov & Elliott 2011). Tangential: Mindlin S_t = 8 G* sqrt(R*
// delta) on the spring history, damping c_t = c_n sqrt(S_t / S_n), Coulomb cap mu F_n, as for
// spheres. The elastic energy (8/15) E* sqrt(R*) delta^{5/2} goes to the ledger. On the ground
// every penetrating vertex is a Hertz point (the vertex contacts of sphero-polyhedra, e.g. LAMMPS
// body/rounded/polyhedron): forces and stiffnesses add (sums of delta_v^{3/2}, delta_v^{1/2}),
// so the ground force derives from a potential, with one damping and one spring at their resultant.
// The formulas are the sphere law's value type (HertzMindlin, contact_law.hpp); this class adds the
// geometry (Hertz points, volume depth, lever arms).
#include <Eigen/Core>

#include <rocksweep/engine/material.hpp>
#include <rocksweep/engine/shape/narrow_phase.hpp>

namespace rocksweep::engine::shape {

// Kinematics of one body of a pair. The ground: inv_mass 0, inv_inertia zero, velocities zero.
struct BodyState {
  Vec3 centre_m = Vec3::Zero();
  Vec3 velocity_m_s = Vec3::Zero();
  Vec3 angular_velocity_rad_s = Vec3::Zero();
  double inv_mass_1_kg = 0.0;
  Eigen::Matrix3d inv_inertia_world = Eigen::Matrix3d::Zero();  // 1/(kg m^2); a sphere: identity / I
};

// Force and everything the engine books for one contact (all "on B"; A gets the opposite force).
struct ContactResponse {
  Vec3 force_on_b_N = Vec3::Zero();
  Vec3 torque_on_a_N_m = Vec3::Zero();
  Vec3 torque_on_b_N_m = Vec3::Zero();
  double normal_force_N = 0.0;                // elastic - damping along n (may be < 0: damping tension)
  double normal_velocity_m_s = 0.0;           // (v_B - v_A) . n at the point; < 0 approaching
  Vec3 relative_velocity_m_s = Vec3::Zero();  // of B's material point relative to A's
  Vec3 damping_force_N = Vec3::Zero();        // normal + tangential damping, for the ledger's trapezoid
  Vec3 spring_force_N = Vec3::Zero();         // tangential spring after the Coulomb cap
  Vec3 spring_m = Vec3::Zero();               // tangential history after this evaluation
  double spring_energy_J = 0.0;               // 1/2 S_t |spring|^2
  double elastic_energy_J = 0.0;              // (8/15) E* sqrt(R*) delta^{5/2} (pairs: h^{5/2})
  double effective_mass_kg = 0.0;
  // The single Hertz spring along n with this contact's elastic energy and force (the virtual
  // unloading of a broken body's pair contacts): depth h / |grad h|, radius R* |grad h|^5.
  double hertz_depth_m = 0.0, hertz_r_star_m = 0.0;
  // The elastic part alone (the ledger's spring step error): on B, and the torques about each centre.
  Vec3 elastic_force_on_b_N = Vec3::Zero(), elastic_torque_on_a_N_m = Vec3::Zero(), elastic_torque_on_b_N_m = Vec3::Zero();
};

class PolyhedralHertzLaw {
 public:
  explicit PolyhedralHertzLaw(const PairCoefficients& pc) : pc_(pc) {}
  const PairCoefficients& coefficients() const { return pc_; }

  // R* = r_A r_B / (r_A + r_B) of the equal-volume radii (a sphere's own radius; the ground:
  // pass r_B = infinity, R* = r_A).
  static double equivalentRadius(double r_a_m, double r_b_m);
  static double effectiveMass(const ContactGeometry& g, const BodyState& a, const BodyState& b);

  // The response to one touching contact. `spring_m` is the stored tangential displacement (zero
  // for a new contact): it is turned onto the current tangent plane, advanced by v_t dt when
  // `advance` (the engine's commit pass; false for a predictor pass that must not change history),
  // and capped by Coulomb.
  ContactResponse respond(const ContactGeometry& g, double r_star_m, const BodyState& a, const BodyState& b, const Vec3& spring_m,
                          double dt_s, bool advance) const;

  double elasticForce_N(double depth_m, double r_star_m) const;
  double elasticEnergy_J(double depth_m, double r_star_m) const;
  // Duration of a central Hertz impact at speed v: the sphere law's hertzCollisionTime_s
  // (contact_law.hpp). With m* = m / beta (ConvexPolyhedron::rotationalMassFactor) it bounds every
  // eccentric impact of that body too.
  double collisionTime_s(double effective_mass_kg, double r_star_m, double impact_speed_m_s) const;

 private:
  PairCoefficients pc_;
};

}  // namespace rocksweep::engine::shape
