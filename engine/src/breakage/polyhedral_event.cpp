// The polyhedral path of a breakage event (docs/POLYHEDRA.md §9): a polyhedral parent's contacts
// are virtually unloaded as for a sphere, then it is cut into its own Laguerre cells, which leave
// with its rigid-body motion. The cells tile the parent, so nothing passes through or is trapped;
// the whole set is pushed out of what the parent touched (siblings stay tiled).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <rocksweep/engine/breakage/ab_t10.hpp>
#include <rocksweep/engine/breakage/breakage_event.hpp>
#include <rocksweep/engine/breakage/polyhedral_breakage.hpp>

namespace rocksweep::engine::breakage {

void BreakageEvents::preparePolyhedral(BreakageHost& host, const BreakageStepData& step, std::size_t i, double probability,
                                       const BreakageColumns& col, std::vector<Replacement>& reps, std::vector<Pending>& pend,
                                       double& virtual_damping) {
  ParticleStore& s = host.particles();
  const shape::ConvexPolyhedron& body = s.polyhedron(i);
  const double mass = s.mass()[i];
  const double d = 2.0 * body.equivalentRadius_m();
  const ContactUnloading un = unloadParent(host, i, mass, d, virtual_damping);

  PolyhedralParent parent;
  parent.shape = &body;
  parent.mass_kg = mass;
  parent.position_m = s.position()[i];
  parent.orientation = s.orientation()[i];
  parent.velocity_m_s = s.velocity()[i];
  parent.angular_velocity_rad_s = s.angularVelocity()[i];
  parent.spin_momentum_kg_m2_s = s.spinMomentum(i);
  const Vec3 push = host.pushOut_m(i);
  // What it pressed into, as planes its fragments stay behind: the surface of each obstacle lies
  // `depth` inside the parent's extreme point toward it. Those the push cleared are left out.
  std::vector<RoomPlane> room;
  const Eigen::Matrix3d rot = parent.orientation.toRotationMatrix();
  for (const auto& [away, depth] : host.contactLimits(i)) {
    const Vec3 b = -away;
    double reach = -std::numeric_limits<double>::infinity();
    for (const Vec3& vert : body.vertices()) reach = std::max(reach, b.dot(rot * vert));
    const double offset = reach - depth - b.dot(push);
    if (offset < reach) room.push_back({b, offset});
  }
  const double z_ref = has_ground_ ? ground_z_ : 0.0;
  const PolyhedralCut cut =
      cutPolyhedron(p_, d_min_, parent, step.max_contact_point_m[i], probability, push, gravity_, z_ref, *rng_, room);
  t_.room_shrunk_cells += cut.room_shrunk_cells;
  t_.min_room_scale = std::min(t_.min_room_scale, cut.min_room_scale);

  Pending e;
  e.parent = i;
  e.mass_kg = mass;
  e.inertia_kg_m2 = body.principalInertiaPerDensity_m5().sum() / 3.0 * mass / body.volume_m3();
  e.origin = s.column(col.origin)[i];
  for (const std::size_t c : col.inherited) e.inherited.push_back(s.column(c)[i]);
  e.x = parent.position_m;
  e.v = parent.velocity_m_s;
  e.w = parent.angular_velocity_rad_s;
  e.generation = s.generation()[i] + 1;
  e.polyhedral = true;
  e.spin_L = parent.spin_momentum_kg_m2_s;
  e.kinetic_J = 0.5 * mass * e.v.squaredNorm() + s.rotationalEnergy_J(i);
  e.fines_kg = cut.fines.mass_kg;
  e.fines_p = cut.fines_momentum_kg_m_s;
  e.fines_L = cut.fines_angular_momentum_kg_m2_s;
  e.items_J = un.withheld_J + un.elastic_tangential_J + un.crushing_J + cut.fines_kinetic_J + cut.fines_potential_J +
              cut.velocity_factor_J - cut.push_out_J + cut.push_spin_J;
  t_.fracture_J += un.withheld_J;
  t_.tangential_elastic_J += un.elastic_tangential_J;
  t_.crushing_J += un.crushing_J;
  t_.pinned += un.pinned ? 1 : 0;
  t_.driven_crushes += un.driven ? 1 : 0;
  t_.backed_partners += un.backed_partners;
  t_.fines_kinetic_J += cut.fines_kinetic_J;
  t_.fines_potential_J += cut.fines_potential_J;
  t_.velocity_factor_J += cut.velocity_factor_J;
  t_.push_out_J -= cut.push_out_J;
  t_.proxy_spin_J += cut.push_spin_J;
  t_.fines_momentum += cut.fines_momentum_kg_m_s;
  t_.fines_angular_momentum += cut.fines_angular_momentum_kg_m2_s;
  t_.max_push_m = std::max(t_.max_push_m, push.norm());
  t_.fit_error_sum += cut.fit_error;
  t_.max_t10_pct = std::max(t_.max_t10_pct, cut.t10_pct);
  t_.small_cells += cut.small_cells;
  ++t_.polyhedral_events;
  if (e.origin == 1.0) {
    if (cut.fines.mass_kg > 0.0) t_.fines.push_back(cut.fines);
    t_.fines_cap_kg += cut.cap_mass_kg;
    t_.fines_below_d_min_kg += cut.fines.mass_kg - cut.cap_mass_kg;
  }
  Replacement rep;
  rep.parent = i;
  rep.siblings_pass_through = false;  // cells tile the parent: siblings touch, never overlap
  for (const ParticleInit& f : cut.fragments) {
    ParticleInit pi = f;
    pi.material = s.material()[i];
    pi.generation = e.generation;
    pi.breakable = true;
    rep.fragments.push_back(std::move(pi));
  }
  reps.push_back(std::move(rep));
  pend.push_back(e);
  t_.max_generation = std::max(t_.max_generation, e.generation);
}

}  // namespace rocksweep::engine::breakage
