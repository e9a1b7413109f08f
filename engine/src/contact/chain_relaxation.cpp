// The crushed particle's force chain unloads (contact/chain_relaxation.hpp, docs/MODEL.md §6).
#include <rocksweep/engine/contact/chain_relaxation.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <rocksweep/engine/contact_law.hpp>

namespace rocksweep::engine {
namespace {

constexpr int kBisections = 60;

struct Contact {
  std::size_t q = 0;  // partner index; unused for the ground
  bool ground = false;
  const PairCoefficients* pc = nullptr;
  double r_eff = 0.0;
  const PairState* history = nullptr;  // tangential spring, or null
  bool booked = true;                  // false: a fresh overlap with a new fragment
};

// Elastic energy (normal and tangential springs, as contact_queries counts it) of j's contacts
// that are booked, minus j's potential energy, at j's position xj; and the elastic push along n.
double energyAt(const Vec3& xj, std::size_t j, const std::vector<Contact>& contacts, const ParticleStore& store,
                const ContactSetup& setup, const Vec3& n, double& push) {
  const auto x = store.position();
  const auto r = store.radius();
  const Vec3 g = setup.gravity.vector_m_s2();
  double u = -store.mass()[j] * g.dot(xj);
  Vec3 f = store.mass()[j] * g;
  for (const Contact& c : contacts) {
    const HertzMindlin law{*c.pc};
    Vec3 normal;
    double delta;
    if (c.ground) {
      delta = setup.ground_z_m - (xj.z() - r[j]);
      normal = Vec3::UnitZ();
    } else {
      const Vec3 d = xj - x[c.q];
      const double dist = d.norm();
      delta = r[j] + r[c.q] - dist;
      normal = d / dist;
    }
    if (delta <= 0.0) continue;
    f += law.normal(c.r_eff, 1.0, delta, 0.0).f_el * normal;
    if (!c.booked) continue;
    u += law.normalEnergy_J(c.r_eff, delta);
    if (c.history)
      u += HertzMindlin::springEnergy_J(law.tangentialStiffness(law.sqrtRDelta(c.r_eff, delta)), c.history->spring_m);
  }
  push = -f.dot(n);  // > 0: j's contacts still push it back toward the crushed particle
  return u;
}

}  // namespace

ChainRelaxation relaxCrushedPartners(std::span<const CrushedPartner> partners, ParticleStore& store, const NeighborList& nl,
                                     const EngineColumns& cols, const ContactSetup& setup, std::size_t first_new) {
  ChainRelaxation out;
  if (partners.empty()) return out;
  auto x = store.position();
  const auto r = store.radius();
  const auto mat = store.material();
  const auto ids = store.id();
  const auto act = nl.active();
  const auto hist = nl.history();
  for (const CrushedPartner& p : partners) {
    const auto found = std::find(ids.begin(), ids.end(), p.id);
    if (found == ids.end()) continue;  // it broke in the same step
    const auto j = static_cast<std::size_t>(found - ids.begin());
    if (store.isPolyhedron(j)) continue;
    std::vector<Contact> contacts;
    bool touches_polyhedron = false;
    if (setup.has_ground && setup.ground_z_m - (x[j].z() - r[j]) > 0.0)
      contacts.push_back({0, true, &setup.pairs->at(mat[j], setup.ground_material), r[j],
                          store.column(cols.ground_active)[j] ? &store.column(cols.ground_history)[j] : nullptr, true});
    // Every body within reach of a move by j's radius (not only list partners: a fragment placed
    // clear of j may come to hold it back); the list's flags say which pairs pass through or
    // involve a polyhedron.
    for (std::size_t q = 0; q < store.size(); ++q) {
      if (q == j || (x[q] - x[j]).norm() >= r[q] + 2.0 * r[j]) continue;
      const std::int64_t e = nl.find(j, q);
      const std::uint8_t flag = e >= 0 ? act[static_cast<std::size_t>(e)] : 0;
      if (flag == NeighborList::kPassThrough) continue;  // no force between them
      if (flag == NeighborList::kShapePair || store.isPolyhedron(q)) {
        touches_polyhedron = true;
        continue;
      }
      contacts.push_back({q, false, &setup.pairs->at(mat[j], mat[q]), r[q] * r[j] / (r[q] + r[j]),
                          e >= 0 && flag ? &hist[static_cast<std::size_t>(e)] : nullptr, q < first_new});
    }
    if (touches_polyhedron || contacts.empty()) continue;
    const Vec3 x0 = x[j];
    const auto at = [&](double s, double& push) { return energyAt(x0 - s * p.push, j, contacts, store, setup, p.push, push); };
    double push = 0.0;
    const double u0 = at(0.0, push);
    if (!(push > 0.0)) continue;
    // Bracket the balance: j moves at most by the deepest overlap its contacts hold now (past it
    // none of the compression its load put in is left to release).
    double lo = 0.0, hi = 0.0;
    for (const Contact& c : contacts)
      if (c.booked) hi = std::max(hi, c.ground ? setup.ground_z_m - (x0.z() - r[j]) : r[j] + r[c.q] - (x0 - x[c.q]).norm());
    if (!(hi > 0.0)) continue;
    at(hi, push);
    if (push > 0.0) {
      // Still pushed back at that depth: relax to it.
      lo = hi;
    } else {
      for (int k = 0; k < kBisections; ++k) {
        const double mid = 0.5 * (lo + hi);
        at(mid, push);
        (push > 0.0 ? lo : hi) = mid;
      }
    }
    double p1 = 0.0;
    out.released_J += u0 - at(lo, p1);
    x[j] = x0 - lo * p.push;
    if (cols.asleep.valid()) store.column(cols.asleep)[j] = 0, store.column(cols.calm)[j] = 0;
    ++out.partners;
    out.max_shift_m = std::max(out.max_shift_m, lo);
  }
  return out;
}

}  // namespace rocksweep::engine
