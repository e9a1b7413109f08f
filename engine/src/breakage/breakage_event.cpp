#include <rocksweep/engine/breakage/breakage_event.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include <Eigen/Geometry>

#include <rocksweep/common/scene_facts.hpp>
#include <rocksweep/engine/breakage/ab_t10.hpp>
#include <rocksweep/engine/breakage/fragment_placement.hpp>
#include <rocksweep/engine/breakage/fragment_release.hpp>
#include <rocksweep/engine/breakage/random.hpp>

namespace rocksweep::engine::breakage {
namespace {

constexpr double kTrappedFraction = 0.5;  // a proxy with less room than this x r_eq is trapped

double diameterOf(const ParticleStore& s, std::size_t i, const std::vector<Material>& materials) {
  const double rho = materials[static_cast<std::size_t>(s.material()[i])].density_kg_m3;
  return common::equivalentDiameter_m(s.mass()[i], rho);
}

}  // namespace

std::vector<std::pair<std::string, double>> EventTotals::energyItems() const {
  return {{"fracture", fracture_J},           {"contact_tangential_elastic", tangential_elastic_J},
          {"fines_kinetic", fines_kinetic_J}, {"fines_potential", fines_potential_J},
          {"proxy_spin", proxy_spin_J},       {"velocity_factor", velocity_factor_J},
          {"push_out_potential", push_out_J}, {"new_contact_elastic", new_contact_elastic_J},
          {"audit_correction", audit_J},      {"crushing", crushing_J}};
}

BreakageEvents::BreakageEvents(BreakageParams params, const BreakageContext& ctx)
    : p_(std::move(params)), rng_(ctx.rng), has_ground_(ctx.has_ground), ground_z_(ctx.ground_z_m), gravity_(ctx.gravity) {}

ContactUnloading BreakageEvents::unloadParent(BreakageHost& host, std::size_t i, double mass_kg, double d_m,
                                              double& virtual_damping, double crack_area_m2) {
  double fracture = 0.0;
  if (p_.fracture_energy == FractureEnergy::kThreshold) fracture = mass_kg * minSpecificEnergy(p_.rule, d_m);
  if (p_.fracture_energy == FractureEnergy::kSurface) {
    // Griffith: G_c = K_IC^2 (1 - nu^2) / E per m^2 of crack (plane strain; the rock's own E, not the scaled one).
    const Material& rock = host.materials()[static_cast<std::size_t>(host.particles().material()[i])];
    const double k = p_.fracture_toughness_Pa_sqrt_m;
    fracture = k * k * (1.0 - rock.poisson_ratio * rock.poisson_ratio) / rock.unscaled_youngs_modulus_Pa * crack_area_m2;
  }
  t_.crack_area_m2 += crack_area_m2;
  const ContactUnloading un = host.unloadContacts(i, fracture);
  virtual_damping += un.damping_J;
  t_.virtual_damping_J += un.damping_J;
  t_.unloaded_contacts += un.contacts;
  t_.fracture_unpaid_J += fracture - un.withheld_J;
  return un;
}

void BreakageEvents::setBlockDiameter(double d_m) { d_min_ = effectiveMinSize(p_, d_m); }

void BreakageEvents::execute(BreakageHost& host, const BreakageStepData& step, const std::vector<std::size_t>& ready,
                             const std::vector<double>& probability, const BreakageColumns& col) {
  ParticleStore& s = host.particles();
  const std::vector<Material>& materials = host.materials();
  const double z_ref = has_ground_ ? ground_z_ : 0.0;
  const auto potential = [&](double mass, const Vec3& x) { return mass * gravity_.g_m_s2 * gravity_.height_m(x, z_ref); };
  // Two candidates within reach of each other's fragments (equal-volume spheres at the cells'
  // centroids poke out of the parent by up to their radius) would be placed blind to each other
  // and could share a contact: the second waits.
  std::vector<std::size_t> cand;
  std::vector<double> prob;
  {
    const auto pos = s.position();
    for (std::size_t k = 0; k < ready.size(); ++k) {
      bool clash = false;
      const double dk = diameterOf(s, ready[k], materials);
      for (std::size_t c : cand) clash = clash || (pos[ready[k]] - pos[c]).norm() < dk + diameterOf(s, c, materials);
      if (!clash) cand.push_back(ready[k]), prob.push_back(probability[k]);
    }
  }
  const double stored_before = host.storedEnergy_J();
  double virtual_damping = 0.0, step_items = 0.0;
  std::vector<Replacement> reps;
  std::vector<Pending> pend;
  for (std::size_t k = 0; k < cand.size(); ++k) {
    const std::size_t i = cand[k];
    const bool poly_parent = s.isPolyhedron(i);
    if (poly_parent && p_.polyhedral_fragments) {
      preparePolyhedral(host, step, i, prob[k], col, reps, pend, virtual_damping);
      continue;
    }
    const auto x = s.position();
    const Eigen::Vector3d xi = x[i];
    const double d = diameterOf(s, i, materials);
    const double mass = s.mass()[i];
    Eigen::Vector3d dir = step.max_contact_point_m[i] - xi;
    dir = dir.norm() > 0.0 ? Eigen::Vector3d(dir.normalized()) : Eigen::Vector3d(0, 0, -1);
    const BreakageOutcome out = fragmentParticle(p_, d_min_, d, mass, dir, prob[k], *rng_);
    // Centroids as offsets whose first moment is zero (the tessellated sphere's centroid is the
    // parent's centre only to the cut tolerance): the fragments' centre of mass is the parent's.
    Eigen::Vector3d c_bar = Eigen::Vector3d::Zero();
    double m_frag = 0.0;
    for (const Fragment& f : out.fragments) c_bar += f.mass_kg * f.offset_m, m_frag += f.mass_kg;
    if (m_frag > 0.0) c_bar /= m_frag;
    std::vector<Eigen::Vector3d> centroids;
    std::vector<double> r_eq;
    for (const Fragment& f : out.fragments) {
      centroids.push_back(xi + (f.offset_m - c_bar));
      r_eq.push_back(f.equivalent_radius_m);
    }
    // Bodies the parent passes through (its siblings from an earlier event) are no obstacles: its
    // fragments pass through them too (BreakageHost::replace).
    const std::vector<std::size_t> through = host.passThroughPartners(i);
    std::vector<SphereObstacle> obstacles;
    const auto rad = s.radius();
    for (std::size_t j = 0; j < s.size(); ++j) {
      if (j == i || std::binary_search(through.begin(), through.end(), j)) continue;
      if ((x[j] - xi).norm() < 0.5 * d + rad[j] + rad[i]) obstacles.push_back({x[j], rad[j]});
    }
    PlacementOptions popt;
    popt.container = SphereObstacle{xi, 0.5 * d};
    if (p_.siblings_pass_through) {
      popt.siblings_pass_through = true;
      popt.min_radius_fraction = 1.0;
      popt.trapped_fraction = kTrappedFraction;
    }
    const ProxyPlacement place =
        placeProxies(centroids, r_eq, obstacles, has_ground_ ? std::optional<double>(ground_z_) : std::nullopt, popt);
    t_.max_push_m = std::max(t_.max_push_m, place.max_push_m);
    std::vector<std::size_t> kept, trapped;
    for (std::size_t f = 0; f < out.fragments.size(); ++f) (place.trapped[f] ? trapped : kept).push_back(f);
    t_.fit_error_sum += out.tessellation_fit_error;
    t_.merged_cells += out.merged_cells;
    t_.max_t10_pct = std::max(t_.max_t10_pct, out.t10_pct);
    const ContactUnloading un = unloadParent(host, i, mass, d, virtual_damping, out.crack_area_m2);
    Pending e;
    e.parent = i;
    e.mass_kg = mass;
    e.inertia_kg_m2 = 1.0 / s.invInertia()[i];
    // A polyhedral parent broken into sphere proxies: its tensor gives the spin (docs/POLYHEDRA.md §9).
    const Eigen::Matrix3d parent_tensor = poly_parent ? s.inertiaWorld(i) : Eigen::Matrix3d::Zero();
    if (poly_parent) {
      e.polyhedral = true;
      e.inertia_kg_m2 = parent_tensor.trace() / 3.0;
      e.spin_L = s.spinMomentum(i);
      e.kinetic_J = 0.5 * mass * s.velocity()[i].squaredNorm() + s.rotationalEnergy_J(i);
    }
    e.origin = s.column(col.origin)[i];
    for (const std::size_t c : col.inherited) e.inherited.push_back(s.column(c)[i]);
    e.x = xi;
    e.v = s.velocity()[i];
    e.w = s.angularVelocity()[i];
    e.generation = s.generation()[i] + 1;
    e.items_J = un.withheld_J + un.elastic_tangential_J + un.crushing_J;
    t_.crushing_J += un.crushing_J;
    t_.pinned += un.pinned ? 1 : 0;
    t_.backed_partners += un.backed_partners;
    t_.fracture_J += un.withheld_J;
    t_.tangential_elastic_J += un.elastic_tangential_J;
    ReleaseInput rel;
    rel.parent_mass_kg = mass;
    rel.parent_position_m = e.x;
    rel.velocity_m_s = e.v;
    rel.spin_rad_s = e.w;
    rel.parent_inertia_kg_m2 = e.inertia_kg_m2;
    if (poly_parent) rel.parent_inertia_tensor = &parent_tensor;
    rel.velocity_factor = p_.fragment_velocity_factor;

    e.fines_kg = out.fines.mass_kg;
    for (std::size_t f : trapped) {
      // Pressed between other bodies with no room for half its radius: its mass leaves as fines
      // (such a proxy would squeeze through its neighbours).
      ++t_.trapped;
      e.fines_kg += out.fragments[f].mass_kg;
      if (e.origin == 1.0) {
        t_.fines.push_back({out.fragments[f].mass_kg, 2.0 * r_eq[f], out.t10_pct, 1.0});
        t_.fines_trapped_kg += out.fragments[f].mass_kg;
      }
    }
    // Trapped proxies leave from the parent's centre (they are fines): recentre on the kept ones.
    Eigen::Vector3d c_kept = Eigen::Vector3d::Zero();
    double m_kept = 0.0;
    for (std::size_t f : kept) c_kept += out.fragments[f].mass_kg * (centroids[f] - e.x), m_kept += out.fragments[f].mass_kg;
    if (m_kept > 0.0) c_kept /= m_kept;
    double push_pe = 0.0;
    for (std::size_t f : kept) {
      const Fragment& fr = out.fragments[f];
      ReleaseBody b;
      b.mass_kg = fr.mass_kg;
      b.offset_m = centroids[f] - e.x - c_kept;
      b.position_m = place.position_m[f] - c_kept;
      // A proxy spins like its cell on average: the cell's mean principal moment.
      b.inertia_kg_m2 = fr.inertia_kg_m2.trace() / 3.0;
      push_pe += potential(b.mass_kg, b.position_m) - potential(b.mass_kg, e.x + b.offset_m);
      rel.bodies.push_back(b);
      t_.min_proxy_fraction = std::min(t_.min_proxy_fraction, place.radius_m[f] / r_eq[f]);
    }
    // The parent's inertia may exceed the sphere's that was cut (a fragment's proxy spins like its
    // polyhedral cell): the kept fragments' spin inertia takes their share of the difference, so
    // that spinning with the parent conserves its angular momentum without creating energy.
    double spin_sum = 0.0, orbital = 0.0;
    for (const ReleaseBody& b : rel.bodies)
      spin_sum += b.inertia_kg_m2, orbital += b.mass_kg * (2.0 / 3.0) * b.offset_m.squaredNorm();
    const double share = (mass - e.fines_kg) / mass * e.inertia_kg_m2;
    if (spin_sum > 0.0 && share > orbital)
      for (ReleaseBody& b : rel.bodies) b.inertia_kg_m2 *= (share - orbital) / spin_sum;
    rel.fines_mass_kg = e.fines_kg;
    const Release r = releaseFragments(rel);
    if (poly_parent) {
      e.fines_p = r.fines_momentum_kg_m_s;
      e.fines_L = r.fines_angular_momentum_kg_m2_s;
    }
    const double fines_pe = potential(e.fines_kg, e.x);
    t_.fines_kinetic_J += r.fines_kinetic_J;
    t_.fines_potential_J += fines_pe;
    t_.proxy_spin_J += r.proxy_spin_J;
    t_.velocity_factor_J += r.velocity_factor_J;
    t_.push_out_J -= push_pe;
    t_.fines_momentum += r.fines_momentum_kg_m_s;
    t_.fines_angular_momentum += r.fines_angular_momentum_kg_m2_s;
    e.items_J += r.fines_kinetic_J + fines_pe + r.proxy_spin_J + r.velocity_factor_J - push_pe;
    if (e.origin == 1.0) {
      if (out.fines.mass_kg > 0.0) t_.fines.push_back(out.fines);
      t_.fines_cap_kg += out.cap_mass_kg;
      t_.fines_below_d_min_kg += out.fines.mass_kg - out.cap_mass_kg;
    }
    Replacement rep;
    rep.parent = i;
    rep.siblings_pass_through = p_.siblings_pass_through;
    if (p_.crushed_chain_relaxes) rep.crushed_partners = un.crushed_partners;
    for (std::size_t q = 0; q < kept.size(); ++q) {
      const std::size_t f = kept[q];
      ParticleInit pi;
      pi.position_m = rel.bodies[q].position_m;
      pi.velocity_m_s = r.velocity_m_s[q];
      pi.angular_velocity_rad_s = r.spin_rad_s[q];
      pi.radius_m = place.radius_m[f];
      pi.mass_kg = rel.bodies[q].mass_kg;
      pi.inertia_kg_m2 = rel.bodies[q].inertia_kg_m2;
      pi.material = s.material()[i];
      pi.generation = e.generation;
      pi.breakable = true;
      rep.fragments.push_back(pi);
    }
    reps.push_back(std::move(rep));
    pend.push_back(e);
    t_.max_generation = std::max(t_.max_generation, e.generation);
  }
  if (reps.empty()) return;
  const std::vector<std::vector<std::size_t>> idx = host.replace(reps);
  ParticleStore& s2 = host.particles();
  auto vel = s2.velocity();
  auto spin = s2.angularVelocity();
  const auto strength = s2.column(col.strength);
  const auto origin = s2.column(col.origin);
  const auto mass = s2.mass();
  const auto inv_i = s2.invInertia();
  const auto pos = s2.position();
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const Pending& e = pend[k];
    for (std::size_t j : idx[k]) {
      strength[j] = uniform01(*rng_);  // a fresh strength for every fragment
      origin[j] = e.origin;
      for (std::size_t c = 0; c < col.inherited.size(); ++c) s2.column(col.inherited[c])[j] = e.inherited[c];
    }
    // Energy stored in fresh overlaps with other bodies (a pushed-out proxy may still touch one).
    const double new_elastic = host.elasticEnergy_J(idx[k]);
    t_.new_contact_elastic_J -= new_elastic;
    double items = e.items_J - new_elastic;
    // Audit: an event may not create energy. If it would, the fragments' motion apart from their
    // common rigid-body motion (the centre-of-mass velocity and the spin Omega that carries their
    // angular momentum) is scaled down: momentum and angular momentum stay exact, and the
    // correction is booked in joules.
    if (items < 0.0 && !idx[k].empty()) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero(), x_cm = Eigen::Vector3d::Zero();
      double m_sum = 0.0;
      for (std::size_t j : idx[k]) p += mass[j] * vel[j], x_cm += mass[j] * pos[j], m_sum += mass[j];
      const Eigen::Vector3d v_cm = p / m_sum;
      x_cm /= m_sum;
      Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
      Eigen::Vector3d l_cm = Eigen::Vector3d::Zero();
      for (std::size_t j : idx[k]) {
        const Eigen::Vector3d r = pos[j] - x_cm;
        inertia += mass[j] * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose()) + s2.inertiaWorld(j);
        l_cm += r.cross(mass[j] * (vel[j] - v_cm)) + s2.spinMomentum(j);
      }
      const Eigen::Vector3d omega = inertia.ldlt().solve(l_cm);
      double k_rel = 0.0;
      for (std::size_t j : idx[k]) {
        const Eigen::Vector3d u = vel[j] - v_cm - omega.cross(pos[j] - x_cm), sj = spin[j] - omega;
        k_rel += 0.5 * mass[j] * u.squaredNorm() + 0.5 * sj.dot(s2.inertiaWorld(j) * sj);
      }
      const double take = std::min(-items, k_rel);
      const double lambda = k_rel > 0.0 ? std::sqrt((k_rel - take) / k_rel) : 1.0;
      for (std::size_t j : idx[k]) {
        const Eigen::Vector3d rigid = v_cm + omega.cross(pos[j] - x_cm);
        vel[j] = rigid + lambda * (vel[j] - rigid);
        s2.setAngularVelocity(j, omega + lambda * (spin[j] - omega));
      }
      ++t_.audit_corrections;
      t_.audit_J += take;
      items += take;
      const double ke_parent =
          e.polyhedral ? e.kinetic_J : 0.5 * e.mass_kg * e.v.squaredNorm() + 0.5 * e.inertia_kg_m2 * e.w.squaredNorm();
      t_.audit_max_excess_rel = std::max(t_.audit_max_excess_rel, -items / std::max(ke_parent, 1e-300));
    }
    step_items += items;
    // Conservation check of the event (exact for factor 1 without an audit correction).
    if (idx[k].empty()) continue;  // all of it went to fines: nothing left to check
    Eigen::Vector3d p = e.fines_kg * e.v, l = e.x.cross(e.fines_kg * e.v) + (e.fines_kg / e.mass_kg) * e.inertia_kg_m2 * e.w;
    if (e.polyhedral) p = e.fines_p, l = e.fines_L;  // the fines' exact share (about the origin)
    for (std::size_t j : idx[k])
      p += mass[j] * vel[j],
          l += pos[j].cross(mass[j] * vel[j]) + (s2.isPolyhedron(j) ? s2.spinMomentum(j) : Eigen::Vector3d(spin[j] / inv_i[j]));
    const Eigen::Vector3d p0 = e.mass_kg * e.v,
                          l0 = e.x.cross(p0) + (e.polyhedral ? e.spin_L : Eigen::Vector3d(e.inertia_kg_m2 * e.w));
    const double p_scale = std::max(p0.norm(), 1e-300);
    const double l_scale = std::max(e.x.norm() * p0.norm() + l0.norm(), 1e-300);
    t_.max_momentum_error_rel = std::max(t_.max_momentum_error_rel, (p - p0).norm() / p_scale);
    t_.max_angular_momentum_error_rel = std::max(t_.max_angular_momentum_error_rel, (l - l0).norm() / l_scale);
  }
  // The crushed particles' chains unloaded in replace(): their partners' released spring energy is
  // the crushing's (fresh overlaps with the fragments are booked above).
  const ChainRelaxation chain = host.lastChainRelaxation();
  step_items += chain.released_J;
  t_.crushing_J += chain.released_J;
  t_.chain_partners += chain.partners;
  t_.max_chain_shift_m = std::max(t_.max_chain_shift_m, chain.max_shift_m);
  t_.events += idx.size();
  if (t_.first_event_s < 0.0) t_.first_event_s = step.time_s;
  t_.last_event_s = step.time_s;
  const double measured = stored_before - host.storedEnergy_J() - virtual_damping;
  t_.itemisation_error = std::max(t_.itemisation_error, std::abs(measured - step_items) / std::max(stored_before, 1e-300));
  host.addBreakageEnergy(step_items);
}

}  // namespace rocksweep::engine::breakage
