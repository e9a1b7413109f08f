#include <rocksweep/engine/shape/polyhedral_contact_law.hpp>

#include <cmath>
#include <limits>

#include <rocksweep/engine/contact_law.hpp>

namespace rocksweep::engine::shape {

double PolyhedralHertzLaw::equivalentRadius(double r_a_m, double r_b_m) {
  if (std::isinf(r_b_m)) return r_a_m;
  if (std::isinf(r_a_m)) return r_b_m;
  return r_a_m * r_b_m / (r_a_m + r_b_m);
}

double PolyhedralHertzLaw::effectiveMass(const ContactGeometry& g, const BodyState& a, const BodyState& b) {
  const Vec3 ca = (g.point_m - a.centre_m).cross(g.normal);
  const Vec3 cb = (g.point_m - b.centre_m).cross(g.normal);
  const double inv = a.inv_mass_1_kg + b.inv_mass_1_kg + ca.dot(a.inv_inertia_world * ca) + cb.dot(b.inv_inertia_world * cb);
  return inv > 0.0 ? 1.0 / inv : std::numeric_limits<double>::infinity();
}

double PolyhedralHertzLaw::elasticForce_N(double depth_m, double r_star_m) const {
  return depth_m > 0.0 ? HertzMindlin{pc_}.depthForce_N(std::sqrt(r_star_m), depth_m) : 0.0;
}

double PolyhedralHertzLaw::elasticEnergy_J(double depth_m, double r_star_m) const {
  return depth_m > 0.0 ? HertzMindlin{pc_}.depthEnergy_J(std::sqrt(r_star_m), depth_m) : 0.0;
}

double PolyhedralHertzLaw::collisionTime_s(double effective_mass_kg, double r_star_m, double impact_speed_m_s) const {
  return hertzCollisionTime_s(effective_mass_kg, r_star_m, pc_.e_star_Pa, impact_speed_m_s);
}

ContactResponse PolyhedralHertzLaw::respond(const ContactGeometry& g, double r_star_m, const BodyState& a, const BodyState& b,
                                            const Vec3& spring_m, double dt_s, bool advance) const {
  ContactResponse out;
  const HertzMindlin law{pc_};
  const Vec3& n = g.normal;
  const double sqrt_r = std::sqrt(r_star_m);
  double sqrt_rd, f_el;
  Vec3 f_el_on_b = Vec3::Zero(), t_el_on_a = Vec3::Zero(), t_el_on_b = Vec3::Zero();
  if (g.has_volume_depth) {
    // Hertz on the volume depth h: U = (8/15) E* sqrt(R*) h^{5/2}, force and torque -U'(h) grad h
    // (exactly the work of U). Stiffness along n: U''(h) |grad_x h|^2.
    const double h = g.volume_depth_m, gx = g.volume_depth_grad_x.norm();
    const double fh = law.depthForce_N(sqrt_r, h);
    sqrt_rd = sqrt_r * std::sqrt(h) * gx * gx;
    f_el = fh * gx;
    f_el_on_b = -fh * g.volume_depth_grad_x;
    const Vec3 t_o = -fh * g.volume_depth_grad_theta;  // on B, about the gradient's origin
    t_el_on_b = t_o + (g.gradient_origin_m - b.centre_m).cross(f_el_on_b);
    t_el_on_a = -t_o - (g.gradient_origin_m - a.centre_m).cross(f_el_on_b);
    out.elastic_energy_J = law.depthEnergy_J(sqrt_r, h);
    out.hertz_depth_m = gx > 0.0 ? h / gx : 0.0;
    out.hertz_r_star_m = r_star_m * std::pow(gx, 5.0);
  } else {
    // Sums over the Hertz points: F = (4/3) E* sqrt(R*) sum d^{3/2}, normal stiffness dF/dz =
    // 2 E* sqrt(R*) sum d^{1/2} (every point approaches together), Mindlin alike.
    sqrt_rd = sqrt_r * g.sum_depth_1_2;
    f_el = law.pointsForce_N(sqrt_r, g.sum_depth_3_2);
    f_el_on_b = f_el * n;
    out.elastic_energy_J = law.pointsEnergy_J(sqrt_r, g.sum_depth_5_2);
    out.hertz_depth_m = g.depth_m;
    out.hertz_r_star_m = r_star_m;
  }
  const double sn = law.normalStiffness(sqrt_rd);
  const Vec3 ra = g.point_m - a.centre_m, rb = g.point_m - b.centre_m;
  const Vec3 vrel = b.velocity_m_s + b.angular_velocity_rad_s.cross(rb) - a.velocity_m_s - a.angular_velocity_rad_s.cross(ra);
  const double vn = vrel.dot(n);
  const double m_eff = effectiveMass(g, a, b);
  const double cn = law.normalDamping(sn, m_eff);
  const double fn = law.normalForce_N(f_el, cn, vn);
  const Vec3 vt = vrel - vn * n;
  const double st = law.tangentialStiffness(sqrt_rd);
  const double ct = law.tangentialDamping(cn);
  Vec3 ht = HertzMindlin::rotateHistory(spring_m, n);
  if (advance) ht += vt * dt_s;
  Vec3 fs, ftd;
  HertzMindlin::coulomb<SpringNorm::kForce>(ht, vt, st, ct, law.frictionCap_N(fn), fs, ftd);
  const Vec3 dissipative = (fn - f_el) * n + fs + ftd;  // damping and friction, at the point
  out.force_on_b_N = f_el_on_b + dissipative;
  if (g.has_volume_depth) {
    out.torque_on_b_N_m = t_el_on_b + rb.cross(dissipative);
    out.torque_on_a_N_m = t_el_on_a - ra.cross(dissipative);
  } else {
    out.torque_on_b_N_m = rb.cross(out.force_on_b_N);
    out.torque_on_a_N_m = -ra.cross(out.force_on_b_N);
    t_el_on_b = rb.cross(f_el_on_b);
    t_el_on_a = -ra.cross(f_el_on_b);
  }
  out.elastic_force_on_b_N = f_el_on_b;
  out.elastic_torque_on_a_N_m = t_el_on_a;
  out.elastic_torque_on_b_N_m = t_el_on_b;
  out.normal_force_N = fn;
  out.normal_velocity_m_s = vn;
  out.relative_velocity_m_s = vrel;
  out.damping_force_N = (-cn * vn) * n + ftd;
  out.spring_force_N = fs;
  out.spring_m = ht;
  out.spring_energy_J = HertzMindlin::springEnergy_J(st, ht);
  out.effective_mass_kg = m_eff;
  return out;
}

}  // namespace rocksweep::engine::shape
