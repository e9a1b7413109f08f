#include <rocksweep/engine/breakage/polyhedral_breakage.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <span>

#include <rocksweep/engine/shape/polyhedral_fragmenter.hpp>

namespace rocksweep::engine::breakage {

PolyhedralCut cutPolyhedron(const BreakageParams& p, double d_min_m, const PolyhedralParent& parent, const Vec3& contact_point_m,
                            double breakage_probability, const Vec3& push_m, const Gravity& gravity, double z_ref_m,
                            std::mt19937_64& rng, std::span<const RoomPlane> room) {
  PolyhedralCut out;
  const shape::ConvexPolyhedron& body = *parent.shape;
  const double mass = parent.mass_kg;
  const double v_parent = body.volume_m3();
  const double rho = mass / v_parent;
  const double d_parent = 2.0 * body.equivalentRadius_m();
  const Vec3& v = parent.velocity_m_s;
  const Vec3& w = parent.angular_velocity_rad_s;
  const Vec3& x = parent.position_m;
  const Eigen::Matrix3d rot = parent.orientation.toRotationMatrix();
  out.t10_pct = t10Percent(p.rule, breakage_probability);
  const ProgenyCurve curve(out.t10_pct, p.family);
  const SampledVolumes sampled = sampleFragmentVolumes(curve, d_parent, d_min_m, p.max_fragments_per_event, rng);
  const double f_curve = std::clamp(sampled.fines_volume_m3 / v_parent, 0.0, 1.0);
  out.fines.parent_diameter_m = d_parent;
  out.fines.t10_pct = out.t10_pct;
  out.fines.cutoff_ratio = sampled.fines_cutoff_ratio;
  out.cap_mass_kg = std::min(f_curve * mass, mass * sampled.cap_volume_m3 / v_parent);

  // Fragments: v_k = v + w x c_k, w_k = w (times the velocity factor); everything else is fines.
  const double f = p.fragment_velocity_factor;
  Vec3 p_frag = Vec3::Zero(), l_frag = Vec3::Zero();  // at factor 1, before the push
  double ke_frag = 0.0, pe_frag = 0.0, m_frag = 0.0;
  std::vector<Eigen::Matrix3d> tensors;  // each fragment's world inertia, for the push's spin correction
  Vec3 l_shrink = Vec3::Zero();          // spin angular momentum the room shrink took (at factor f)
  double ke_shrunk = 0.0;                // the spin energy the room shrink took (at factor f)
  if (!sampled.volumes_m3.empty() && f_curve < 1.0) {
    shape::PowerFitOptions options;
    options.iterations = p.laguerre_iterations;
    const Vec3 contact_body = rot.transpose() * (contact_point_m - x);
    const shape::PolyhedralFragmentation cells =
        shape::tessellatePolyhedron(body, sampled.volumes_m3, contact_body, options, rng);
    out.fit_error = cells.fit_error;
    const double scale = std::cbrt(1.0 - f_curve);
    out.cell_scale = scale;
    const double v_min = std::numbers::pi / 6.0 * d_min_m * d_min_m * d_min_m;
    for (const shape::PolyhedralFragment& cell : cells.fragments) {
      const double s3 = scale * scale * scale;
      if (cell.cell.shape.volume_m3() * s3 < 0.5 * v_min) {
        ++out.small_cells;  // a fit left it far below d_min: its mass is below the resolution
        continue;
      }
      auto shape = std::make_shared<const shape::ConvexPolyhedron>(cell.cell.shape.scaled(scale));
      ParticleInit pi;
      pi.mass_kg = rho * shape->volume_m3();
      pi.orientation = (parent.orientation * cell.cell.orientation).normalized();
      const Vec3 c = rot * cell.cell.position_m;  // centroid offset, world axes
      const Vec3 vk = v + w.cross(c);
      const Eigen::Matrix3d rk = pi.orientation.toRotationMatrix();
      const Eigen::Matrix3d jk = rk * (rho * shape->principalInertiaPerDensity_m5()).asDiagonal() * rk.transpose();
      // The room the parent's contacts leave this cell: s with b . (c + s rk v) <= offset for every
      // vertex v and plane (a plane its centroid is already past cannot be met by shrinking).
      double s_room = 1.0;
      for (const RoomPlane& plane : room) {
        const double free = plane.offset_m - plane.normal.dot(c);
        if (!(free > 0.0)) continue;
        const Vec3 b_body = rk.transpose() * plane.normal;
        double reach = 0.0;
        for (const Vec3& vert : shape->vertices()) reach = std::max(reach, b_body.dot(vert));
        if (reach > free) s_room = std::min(s_room, free / reach);
      }
      Eigen::Matrix3d jk_kept = jk;
      if (s_room < 1.0) {
        shape = std::make_shared<const shape::ConvexPolyhedron>(shape->scaled(s_room));
        jk_kept = (s_room * s_room) * jk;  // the same mass in a body s times as large
        l_shrink += (jk - jk_kept) * (f * w);
        ke_shrunk += 0.5 * (f * w).dot((jk - jk_kept) * (f * w));
        ++out.room_shrunk_cells;
        out.min_room_scale = std::min(out.min_room_scale, s_room);
      }
      pi.radius_m = shape->boundingRadius_m();
      p_frag += pi.mass_kg * vk;
      l_frag += (x + c).cross(pi.mass_kg * vk) + jk * w;
      ke_frag += 0.5 * pi.mass_kg * vk.squaredNorm() + 0.5 * w.dot(jk * w);
      pe_frag += pi.mass_kg * gravity.g_m_s2 * gravity.height_m(x + c, z_ref_m);
      m_frag += pi.mass_kg;
      pi.position_m = x + c + push_m;
      pi.velocity_m_s = f * vk;
      pi.angular_velocity_rad_s = f * w;
      pi.polyhedron = std::move(shape);
      out.push_out_J += pi.mass_kg * gravity.g_m_s2 * gravity.rise_m(push_m);
      out.fragments.push_back(std::move(pi));
      tensors.push_back(jk_kept);
    }
  }
  // The push moves every fragment by push_m, which would change their angular momentum about the
  // origin by push_m x their momentum: one common spin correction takes it back (as the sphere
  // path's release does), and the spin energy it changes is booked (`proxy_spin`).
  // The room shrink's lost spin angular momentum is given back by the same correction; its
  // energy (the spin that left with the shrunk inertia) is booked with the correction's.
  const Vec3 l_push = push_m.cross(f * p_frag) - l_shrink;
  out.push_spin_J += ke_shrunk;
  if (!out.fragments.empty() && l_push.squaredNorm() > 0.0) {
    Eigen::Matrix3d j_sum = Eigen::Matrix3d::Zero();
    for (const Eigen::Matrix3d& jk : tensors) j_sum += jk;
    const Vec3 dw = -j_sum.ldlt().solve(l_push);
    for (std::size_t k = 0; k < out.fragments.size(); ++k) {
      const Vec3 w0 = out.fragments[k].angular_velocity_rad_s, w1 = w0 + dw;
      out.push_spin_J += 0.5 * w0.dot(tensors[k] * w0) - 0.5 * w1.dot(tensors[k] * w1);
      out.fragments[k].angular_velocity_rad_s = w1;
    }
  }
  std::stable_sort(out.fragments.begin(), out.fragments.end(),
                   [](const ParticleInit& a, const ParticleInit& b) { return a.mass_kg > b.mass_kg; });
  out.fines.mass_kg = std::max(0.0, mass - m_frag);
  out.fines_momentum_kg_m_s = mass * v - p_frag;
  out.fines_angular_momentum_kg_m2_s = x.cross(mass * v) + parent.spin_momentum_kg_m2_s - l_frag;
  out.fines_kinetic_J = 0.5 * mass * v.squaredNorm() + 0.5 * w.dot(parent.spin_momentum_kg_m2_s) - ke_frag;
  out.fines_potential_J = mass * gravity.g_m_s2 * gravity.height_m(x, z_ref_m) - pe_frag;
  out.velocity_factor_J = (1.0 - f * f) * ke_frag;
  return out;
}

}  // namespace rocksweep::engine::breakage
