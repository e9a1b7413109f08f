// Virtual unloading of a breaking particle's contacts (contact/virtual_unloading.hpp,
// docs/MODEL.md §6): what the intact particle and its partners would have given each other back.
#include <rocksweep/engine/contact/virtual_unloading.hpp>

#include <algorithm>
#include <cmath>

#include <rocksweep/engine/contact_law.hpp>
#include <rocksweep/engine/shape/polyhedral_contact_law.hpp>

namespace rocksweep::engine {
namespace {

struct VirtualContact {
  VirtualContact(std::size_t b, bool on_ground, const PairCoefficients* coefficients, double r, double m)
      : body(b), ground(on_ground), pc(coefficients), r_eff(r), m_eff(m) {}
  std::size_t body = 0;  // index into the virtual bodies (0 is the particle); unused for the ground
  bool ground = false;
  const PairCoefficients* pc = nullptr;
  double r_eff = 0.0, m_eff = 0.0;
  // Contacts with a polyhedron (docs/POLYHEDRA.md §8): kShapeGround re-evaluates the polyhedron's
  // vertex contacts with the ground as it moves; kFrozen is a pair on its last normal (from the
  // particle to the partner), its depth shrinking with their relative displacement along it.
  enum Kind : std::uint8_t { kSphere = 0, kShapeGround = 1, kFrozen = 2 };
  std::uint8_t kind = kSphere;
  bool backed = false;  // the partner is held by its other contacts: it takes no impulse (isBacked)
  double energy0_J = 0.0;
  Vec3 force_on_particle = Vec3::Zero();
  Vec3 normal = Vec3::Zero();
  double depth0 = 0.0;
};

}  // namespace

bool isBacked(const ParticleStore& store, const Gravity& gravity, std::size_t j, const Vec3& n_ij, double fn_ij) {
  // j's other contacts (the ground, bodies other than i) push it back toward i with at least half
  // of i's push: j sits in a force chain, and the intact unloading of i would have given its spring
  // energy to the side that loads it, not flung j into its support (docs/MODEL.md §6).
  if (!(fn_ij > 0.0)) return false;
  const Vec3 others = store.force()[j] - store.mass()[j] * gravity.vector_m_s2() - fn_ij * n_ij;
  return -others.dot(n_ij) >= 0.5 * fn_ij;
}

ContactUnloading unloadContacts(std::size_t i, double withhold_J, ParticleStore& store, const NeighborList& nl,
                                const EngineColumns& cols, const ContactSetup& setup, const PolyhedralContacts* polyhedra) {
  ContactUnloading out;
  const auto x = store.position();
  auto v = store.velocity();
  const auto r = store.radius();
  const auto m = store.mass();
  const auto im = store.invMass();
  const auto mat = store.material();
  // The particle and its contact partners move as a small system under the particle's contact
  // forces alone (normal Hertz + damping, the engine's own law), from the present overlaps until
  // every one of those contacts has opened. A particle pressed between two bodies (a grain under a
  // drop-weight ball) then hands its spring energy back to them as the intact grain would have:
  // the ball rebounds. Pairwise unloading would fling the light particle out instead.
  std::vector<std::size_t> bodies{i};
  std::vector<VirtualContact> contacts;
  const auto tangential = [&](const PairCoefficients& pc, double r_eff, double delta, const PairState& h) {
    const HertzMindlin law{pc};
    out.elastic_tangential_J += HertzMindlin::springEnergy_J(law.tangentialStiffness(law.sqrtRDelta(r_eff, delta)), h.spring_m);
  };
  const bool poly_i = polyhedra && store.isPolyhedron(i);
  if (setup.has_ground && !poly_i) {
    const double delta = setup.ground_z_m - (x[i].z() - r[i]);
    if (delta > 0.0) {
      const PairCoefficients& pc = setup.pairs->at(mat[i], setup.ground_material);
      contacts.push_back({0, true, &pc, r[i], m[i]});
      contacts.back().energy0_J = HertzMindlin{pc}.normalEnergy_J(r[i], delta);
      contacts.back().force_on_particle = Vec3(0.0, 0.0, HertzMindlin{pc}.normal(r[i], m[i], delta, -v[i].z()).fn);
      out.elastic_normal_J += contacts.back().energy0_J;
      if (store.column(cols.ground_active)[i]) tangential(pc, r[i], delta, store.column(cols.ground_history)[i]);
    }
  }
  const auto off = nl.offsets();
  const auto part = nl.partners();
  const auto act = nl.active();
  const auto hist = nl.history();
  for (std::size_t a = 0; a + 1 < off.size(); ++a) {
    for (std::uint32_t e = off[a]; e < off[a + 1]; ++e) {
      const std::size_t b = part[e];
      if ((a != i && b != i) || act[e] == NeighborList::kPassThrough || act[e] == NeighborList::kShapePair) continue;
      const std::size_t j = a == i ? b : a;
      const double rsum = r[i] + r[j], dist = (x[j] - x[i]).norm();
      if (dist >= rsum) continue;
      const PairCoefficients& pc = setup.pairs->at(mat[i], mat[j]);
      const double r_eff = r[i] * r[j] / rsum;
      const Vec3 n_ij = (x[j] - x[i]) / dist;
      const double fn_ij = HertzMindlin{pc}.normal(r_eff, 1.0 / (im[i] + im[j]), rsum - dist, (v[j] - v[i]).dot(n_ij)).fn;
      const bool backed = isBacked(store, setup.gravity, j, n_ij, fn_ij);
      contacts.push_back({bodies.size(), false, &pc, r_eff, backed ? m[i] : 1.0 / (im[i] + im[j])});
      contacts.back().backed = backed;
      contacts.back().energy0_J = HertzMindlin{pc}.normalEnergy_J(r_eff, rsum - dist);
      contacts.back().force_on_particle = -fn_ij * n_ij;
      out.backed_partners += backed ? 1 : 0;
      bodies.push_back(j);
      out.elastic_normal_J += contacts.back().energy0_J;
      if (act[e]) tangential(pc, r_eff, rsum - dist, hist[e]);
    }
  }
  if (polyhedra) {
    if (poly_i && setup.has_ground && store.column(cols.shape_ground)[i].touching) {
      const ShapeContact& c = store.column(cols.shape_ground)[i];
      VirtualContact vc{0, true, &setup.pairs->at(mat[i], setup.ground_material), c.r_star_m, m[i]};
      vc.kind = VirtualContact::kShapeGround;
      // Its elastic force (the one Hertz spring with the contact's energy), for the squeeze test.
      vc.force_on_particle = Vec3(0.0, 0.0, HertzMindlin{*vc.pc}.depthForce_N(std::sqrt(c.hertz_r_star_m), c.hertz_depth_m));
      contacts.push_back(vc);
      out.elastic_normal_J += c.elastic_J;
      if (c.active) out.elastic_tangential_J += c.state.spring_energy_J;
    }
    for (const ShapeContact& c : polyhedra->pairs()) {
      if (!c.touching || (c.a != i && c.b != i)) continue;
      const std::size_t j = c.a == i ? c.b : c.a;
      VirtualContact vc{bodies.size(), false, &setup.pairs->at(mat[i], mat[j]), c.hertz_r_star_m, 1.0 / (im[i] + im[j])};
      vc.kind = VirtualContact::kFrozen;
      vc.normal = c.a == i ? c.normal : Vec3(-c.normal);
      vc.depth0 = c.hertz_depth_m;
      vc.force_on_particle = -HertzMindlin{*vc.pc}.depthForce_N(std::sqrt(c.hertz_r_star_m), c.hertz_depth_m) * vc.normal;
      contacts.push_back(vc);
      bodies.push_back(j);
      out.elastic_normal_J += c.elastic_J;
      if (c.active) out.elastic_tangential_J += c.state.spring_energy_J;
    }
  }
  out.contacts = contacts.size();
  if (contacts.empty()) return out;
  // A sphere squeezed between bodies (its contact forces nearly cancel) is crushed, not unloaded:
  // the intact particle would have stayed put while the bodies that load it kept loading it, and a
  // broken one carries no load, so no body takes an impulse from it and its contacts' spring energy
  // is spent crushing it (the drop-weight test's "all the energy is utilised in breakage"; booked
  // as `crushing`, docs/MODEL.md §6). Replaying them instead flings the light bodies of the force
  // chain: the partner on the ground into the ground, the particle out sideways.
  // A polyhedron is crushed by the same test (its contacts' elastic forces; docs/POLYHEDRA.md §9).
  // Crushed (statically squeezed, or driven in the replay): its contacts' spring energy is spent
  // crushing it, nobody takes an impulse, and its held sphere partners relax with it.
  const auto crush = [&](bool driven) {
    out.pinned = true;
    out.driven = driven;
    out.crushing_J = out.elastic_normal_J;
    for (const VirtualContact& c : contacts)
      if (!c.ground && c.backed && c.kind == VirtualContact::kSphere) {
        const std::size_t j = bodies[c.body];
        out.crushed_partners.push_back({store.id()[j], (x[j] - x[i]).normalized()});
      }
    return out;
  };
  if (contacts.size() >= 2) {
    Vec3 net = Vec3::Zero();
    double magnitude = 0.0;
    for (const VirtualContact& c : contacts) net += c.force_on_particle, magnitude += c.force_on_particle.norm();
    if (net.norm() < 0.5 * magnitude) return crush(false);
  }
  const std::size_t nb = bodies.size();
  std::vector<Vec3> px(nb), pv(nb), v0(nb);
  for (std::size_t k = 0; k < nb; ++k) px[k] = x[bodies[k]], pv[k] = v0[k] = v[bodies[k]];
  double kinetic0 = 0.0;
  for (std::size_t k = 0; k < nb; ++k) kinetic0 += 0.5 * m[bodies[k]] * v0[k].squaredNorm();
  // Sub-step: 400 per Hertz collision time of the stiffest contact at the speed its stored energy
  // gives (the returned energy is then accurate to ~1e-6; tested).
  double h = INFINITY;
  const double speed_scale = std::sqrt(2.0 * out.elastic_normal_J / m[i]) + pv[0].norm();
  for (const VirtualContact& c : contacts) {
    // A polyhedron's face on the ground is several Hertz points: a stiffer contact.
    const double m_c = c.kind == VirtualContact::kShapeGround ? c.m_eff / 8.0 : c.m_eff;
    h = std::min(h, hertzCollisionTime_s(m_c, c.r_eff, c.pc->e_star_Pa, std::max(speed_scale, 1e-9)) / 400.0);
  }
  const auto forces = [&](const std::vector<Vec3>& xs, const std::vector<Vec3>& vs, std::vector<Vec3>& acc) {
    std::fill(acc.begin(), acc.end(), Vec3::Zero());
    bool open = true;
    for (const VirtualContact& c : contacts) {
      Vec3 n;
      double delta, vn;
      if (c.kind != VirtualContact::kSphere) [[unlikely]] {
        double fn = 0.0;
        if (c.kind == VirtualContact::kShapeGround) {
          // The polyhedron moved by dz: the ground plane lowered by dz, from its pose.
          const shape::Plane plane{Vec3::UnitZ(), setup.ground_z_m - (xs[0].z() - x[i].z())};
          const shape::ContactGeometry g = polyhedra->narrowPhase().polyhedronHalfSpace(store.column(cols.world)[i], plane);
          if (!g.touching) continue;
          const HertzMindlin law{*c.pc};
          const double sqrt_r = std::sqrt(c.r_eff);
          const double sn = law.pointsStiffness(sqrt_r, g.sum_depth_1_2);
          n = Vec3(0.0, 0.0, -1.0);
          vn = vs[0].z();
          fn = law.normalForce_N(law.pointsForce_N(sqrt_r, g.sum_depth_3_2), law.normalDamping(sn, c.m_eff), vn);
        } else {
          n = c.normal;
          delta = c.depth0 - ((xs[c.body] - x[bodies[c.body]]) - (xs[0] - x[i])).dot(n);
          if (delta <= 0.0) continue;
          vn = (vs[c.body] - vs[0]).dot(n);
          fn = HertzMindlin{*c.pc}.normal(c.r_eff, c.m_eff, delta, vn).fn;
        }
        open = false;
        acc[0] -= (fn * im[i]) * n;
        if (!c.ground) acc[c.body] += (fn * im[bodies[c.body]]) * n;
        continue;
      }
      if (c.ground) {
        n = Vec3(0.0, 0.0, -1.0);
        delta = setup.ground_z_m - (xs[0].z() - r[i]);
        vn = -vs[0].dot(n);
      } else {
        const Vec3 d = xs[c.body] - xs[0];
        const double dist = d.norm();
        delta = r[i] + r[bodies[c.body]] - dist;
        n = d / dist;
        vn = (vs[c.body] - vs[0]).dot(n);
      }
      if (delta <= 0.0) continue;
      open = false;
      const double fn = HertzMindlin{*c.pc}.normal(c.r_eff, c.m_eff, delta, vn).fn;
      acc[0] -= (fn * im[i]) * n;  // on the particle
      if (!c.ground && !c.backed) acc[c.body] += (fn * im[bodies[c.body]]) * n;
    }
    return open;
  };
  // Classic RK4 on (x, v) of the small system until every contact of the particle has opened.
  std::vector<Vec3> kx[4], kv[4], xs(nb), vs(nb);
  for (int q = 0; q < 4; ++q) kx[q].resize(nb), kv[q].resize(nb);
  const int max_steps = 1000000;
  bool open = false;
  for (int step = 0; step < max_steps && !open; ++step) {
    forces(px, pv, kv[0]);
    kx[0] = pv;
    for (int q = 1; q < 4; ++q) {
      const double f = q == 3 ? h : 0.5 * h;
      for (std::size_t k = 0; k < nb; ++k) xs[k] = px[k] + f * kx[q - 1][k], vs[k] = pv[k] + f * kv[q - 1][k];
      forces(xs, vs, kv[q]);
      kx[q] = vs;
    }
    for (std::size_t k = 0; k < nb; ++k) {
      px[k] += h / 6.0 * (kx[0][k] + 2.0 * kx[1][k] + 2.0 * kx[2][k] + kx[3][k]);
      pv[k] += h / 6.0 * (kv[0][k] + 2.0 * kv[1][k] + 2.0 * kv[2][k] + kv[3][k]);
    }
    open = forces(px, pv, kv[0]);
  }
  // A parent that leaves the replay with more kinetic energy than its contacts held was driven by
  // partners still closing in on it (a light piece between the ground and a landing fragment
  // squirts out, taking the fragment's energy: a 0.77 kg cell left at 329 m/s with 41.8 kJ, its
  // contacts holding 1.65 kJ). That is a collision of a squeezed particle, not its unloading: it is
  // crushed as by the static test above, and the real dynamics go on with its fragments.
  const double parent_gain_J = 0.5 * m[i] * (pv[0].squaredNorm() - v0[0].squaredNorm());
  // Polyhedral parents only for now: on spheres the rule moves the main job's fastest piece by little
  // (p90 3.29 -> 3.06x) and would change results the registered validation holds (CHANGELOG 0.15.0).
  if (poly_i && parent_gain_J > out.elastic_normal_J) return crush(true);
  // The withheld energy comes off the motion that unloading leaves, in the frame of what the
  // particle pushed against: the ground's if it touched it (the ground takes the impulse), else
  // the centre of mass of the particle and its partners (momentum kept). Relative velocities
  // shrink by one factor.
  double kinetic1 = 0.0, m_sum = 0.0;
  Vec3 p_sum = Vec3::Zero();
  bool on_ground = false;
  for (const VirtualContact& c : contacts) on_ground = on_ground || c.ground || c.backed;
  for (std::size_t k = 0; k < nb; ++k) {
    const double mk = m[bodies[k]];
    kinetic1 += 0.5 * mk * pv[k].squaredNorm();
    p_sum += mk * pv[k], m_sum += mk;
  }
  const double gain = kinetic1 - kinetic0;
  out.damping_J = out.elastic_normal_J - out.crushing_J - gain;
  const Vec3 v_ref = on_ground ? Vec3::Zero() : Vec3(p_sum / m_sum);
  double k_rel = 0.0;
  for (std::size_t k = 0; k < nb; ++k) k_rel += 0.5 * m[bodies[k]] * (pv[k] - v_ref).squaredNorm();
  const double w = std::min(std::max(0.0, withhold_J), k_rel);
  const double shrink = w > 0.0 ? std::sqrt((k_rel - w) / k_rel) : 1.0;
  double kinetic2 = 0.0;
  for (std::size_t k = 0; k < nb; ++k) {
    const std::size_t b = bodies[k];
    v[b] = v_ref + shrink * (pv[k] - v_ref);
    kinetic2 += 0.5 * m[b] * v[b].squaredNorm();
    if (k > 0 && cols.asleep.valid()) store.column(cols.asleep)[b] = 0, store.column(cols.calm)[b] = 0;
  }
  out.kinetic_gain_J = kinetic2 - kinetic0;
  out.withheld_J = w > 0.0 ? kinetic1 - kinetic2 : 0.0;
  return out;
}

}  // namespace rocksweep::engine
