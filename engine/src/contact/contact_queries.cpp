// Questions about the present contacts (contact/contact_queries.hpp).
#include <rocksweep/engine/contact/contact_queries.hpp>

#include <algorithm>

#include <rocksweep/engine/contact_law.hpp>

namespace rocksweep::engine {
namespace {
std::span<const ShapeContact> shapePairs(const ContactView& cv) {
  return cv.polyhedra ? cv.polyhedra->pairs() : std::span<const ShapeContact>{};
}
}  // namespace

double elasticEnergy_J(const ContactView& cv, std::span<const std::size_t> indices) {
  const std::size_t n = cv.store.size();
  std::vector<std::uint8_t> sel(n, 0);
  for (std::size_t i : indices) sel[i] = 1;
  const auto x = cv.store.position();
  const auto r = cv.store.radius();
  const auto mat = cv.store.material();
  const auto off = cv.nl.offsets();
  const auto part = cv.nl.partners();
  const auto hist = cv.nl.history();
  double u = 0.0;
  for (std::size_t i = 0; i < n && i + 1 < off.size(); ++i) {
    for (std::uint32_t e = off[i]; e < off[i + 1]; ++e) {
      const std::uint32_t j = part[e];
      if (!sel[i] && !sel[j]) continue;
      // Pass-through: no force, no stored energy; polyhedra: below.
      if (cv.nl.active()[e] == NeighborList::kPassThrough || cv.nl.active()[e] == NeighborList::kShapePair) continue;
      const double rsum = r[i] + r[j];
      const double dist = (x[j] - x[i]).norm();
      if (dist >= rsum) continue;
      const double delta = rsum - dist;
      const PairCoefficients& pc = cv.setup.pairs->at(mat[i], mat[j]);
      const HertzMindlin law{pc};
      const double r_eff = r[i] * r[j] / rsum;
      u += law.normalEnergy_J(r_eff, delta);
      if (cv.nl.active()[e])
        u += HertzMindlin::springEnergy_J(law.tangentialStiffness(law.sqrtRDelta(r_eff, delta)), hist[e].spring_m);
    }
  }
  if (cv.setup.has_ground) {
    for (std::size_t i : indices) {
      if (cv.polyhedra && cv.store.isPolyhedron(i)) continue;
      const double delta = cv.setup.ground_z_m - (x[i].z() - r[i]);
      if (delta <= 0.0) continue;
      const PairCoefficients& pc = cv.setup.pairs->at(mat[i], cv.setup.ground_material);
      const HertzMindlin law{pc};
      u += law.normalEnergy_J(r[i], delta);
      if (cv.store.column(cv.cols.ground_active)[i])
        u += HertzMindlin::springEnergy_J(law.tangentialStiffness(law.sqrtRDelta(r[i], delta)),
                                          cv.store.column(cv.cols.ground_history)[i].spring_m);
    }
  }
  if (cv.polyhedra) u += cv.polyhedra->elasticEnergy_J(cv.store, cv.cols, sel);
  return u;
}

std::vector<double> normalEnergyPerParticle_J(const ContactView& cv) {
  const ParticleStore& st = cv.store;
  std::vector<double> u(st.size(), 0.0);
  const auto x = st.position();
  const auto r = st.radius();
  const auto mat = st.material();
  const auto off = cv.nl.offsets();
  const auto part = cv.nl.partners();
  const auto act = cv.nl.active();
  for (std::size_t i = 0; i + 1 < off.size(); ++i)
    for (std::uint32_t e = off[i]; e < off[i + 1]; ++e) {
      const std::uint32_t j = part[e];
      if (act[e] == NeighborList::kPassThrough || act[e] == NeighborList::kShapePair) continue;  // polyhedra: below
      const double gap = (x[j] - x[i]).norm() - (r[i] + r[j]);
      if (gap >= 0.0) continue;
      const double e_n = HertzMindlin{cv.setup.pairs->at(mat[i], mat[j])}.normalEnergy_J(r[i] * r[j] / (r[i] + r[j]), -gap);
      u[i] += e_n, u[j] += e_n;
    }
  const bool poly = cv.polyhedra != nullptr;
  if (cv.setup.has_ground)
    for (std::size_t i = 0; i < st.size(); ++i) {
      if (poly && st.isPolyhedron(i)) continue;
      const double depth = cv.setup.ground_z_m + r[i] - x[i].z();
      if (depth > 0.0) u[i] += HertzMindlin{cv.setup.pairs->at(mat[i], cv.setup.ground_material)}.normalEnergy_J(r[i], depth);
    }
  if (!poly) return u;
  for (const ShapeContact& c : cv.polyhedra->pairs())
    if (c.touching) u[c.a] += c.elastic_J, u[c.b] += c.elastic_J;
  const auto ground = st.column(cv.cols.shape_ground);
  for (std::uint32_t i : cv.polyhedra->indices())
    if (ground[i].touching) u[i] += ground[i].elastic_J;
  return u;
}

std::vector<std::size_t> contactPartners(const ContactView& cv, std::size_t i) {
  std::vector<std::size_t> out;
  const auto x = cv.store.position();
  const auto r = cv.store.radius();
  const auto off = cv.nl.offsets();
  const auto part = cv.nl.partners();
  for (std::size_t a = 0; a + 1 < off.size(); ++a) {
    for (std::uint32_t e = off[a]; e < off[a + 1]; ++e) {
      const std::size_t b = part[e];
      if (a != i && b != i) continue;
      if (cv.nl.active()[e] == NeighborList::kPassThrough || cv.nl.active()[e] == NeighborList::kShapePair) continue;
      const double rsum = r[a] + r[b];
      if ((x[b] - x[a]).squaredNorm() < rsum * rsum) out.push_back(a == i ? b : a);
    }
  }
  for (const ShapeContact& c : shapePairs(cv))
    if (c.touching && (c.a == i || c.b == i)) out.push_back(c.a == i ? c.b : c.a);
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::size_t> passThroughPartners(const ContactView& cv, std::size_t i) {
  std::vector<std::size_t> out;
  const auto off = cv.nl.offsets();
  const auto part = cv.nl.partners();
  const auto act = cv.nl.active();
  for (std::size_t a = 0; a + 1 < off.size(); ++a) {
    for (std::uint32_t e = off[a]; e < off[a + 1]; ++e) {
      if (act[e] != NeighborList::kPassThrough) continue;
      if (a == i)
        out.push_back(part[e]);
      else if (part[e] == i)
        out.push_back(a);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::uint8_t> touchingMask(const ContactView& cv) {
  const std::size_t n = cv.store.size();
  std::vector<std::uint8_t> touching(n, 0);
  const auto x = cv.store.position();
  const auto r = cv.store.radius();
  const auto off = cv.nl.offsets();
  const auto part = cv.nl.partners();
  const auto act = cv.nl.active();
  for (std::size_t a = 0; a + 1 < off.size(); ++a) {
    for (std::uint32_t e = off[a]; e < off[a + 1]; ++e) {
      if (act[e] == NeighborList::kPassThrough || act[e] == NeighborList::kShapePair) continue;
      const std::size_t b = part[e];
      const double rsum = r[a] + r[b];
      if ((x[b] - x[a]).squaredNorm() < rsum * rsum) touching[a] = touching[b] = 1;
    }
  }
  for (const ShapeContact& c : shapePairs(cv))
    if (c.touching) touching[c.a] = touching[c.b] = 1;
  for (std::size_t i = 0; i < n; ++i) touching[i] |= touchesGround(cv, i) ? 1 : 0;
  return touching;
}

bool touchesGround(const ContactView& cv, std::size_t i) {
  if (cv.polyhedra && cv.store.isPolyhedron(i)) return cv.setup.has_ground && cv.store.column(cv.cols.shape_ground)[i].touching;
  return cv.setup.has_ground && cv.store.position()[i].z() - cv.store.radius()[i] < cv.setup.ground_z_m;
}

std::size_t contactCount(const ContactView& cv) {
  const auto x = cv.store.position();
  const auto r = cv.store.radius();
  const auto off = cv.nl.offsets();
  const auto part = cv.nl.partners();
  std::size_t c = 0;
  for (std::size_t a = 0; a + 1 < off.size(); ++a) {
    for (std::uint32_t e = off[a]; e < off[a + 1]; ++e) {
      const std::size_t b = part[e];
      if (cv.nl.active()[e] == NeighborList::kPassThrough || cv.nl.active()[e] == NeighborList::kShapePair) continue;
      const double rsum = r[a] + r[b];
      if ((x[b] - x[a]).squaredNorm() < rsum * rsum) ++c;
    }
  }
  for (const ShapeContact& s : shapePairs(cv)) c += s.touching;
  for (std::size_t i = 0; i < cv.store.size(); ++i) c += touchesGround(cv, i) ? 1 : 0;
  return c;
}

}  // namespace rocksweep::engine
