// The committing evaluation of sphere pairs (docs/MODEL.md §1), the same evaluation as
// spherePairForcesOneByOne bit for bit (tests/engine/test_sphere_pair_lanes.cpp), faster
// (bench/PAIR_KERNEL.md): a block of neighbour-list entries at a time, it first lists the entries
// that need work without a branch on whether a pair touches (too random to predict), then takes
// the ordinary touching pairs kLanes at a time through the law in lanes (sphere_pair_lanes.hpp)
// and applies every listed entry in list order, the others through pairEntries
// (sphere_pair_entry.hpp): sums, states and wake-ups happen in the one-by-one loop's order.
#include <rocksweep/engine/contact/sphere_kernels.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include <rocksweep/engine/contact_law.hpp>

#include "sphere_pair_entry.hpp"
#include "sphere_pair_lanes.hpp"

namespace rocksweep::engine {

namespace {
using lanes::PairOut;
using sphere_pairs::SphereArrays;

// Listed entries per block: a block's list stays in L1.
constexpr std::size_t kBlock = 256;
// At most this many rows a block: their sums are kept apart and added in row order at the block's
// end, as the one-by-one loop adds them (a row with nothing to add adds zero: -0 becomes +0).
constexpr std::size_t kRows = 256;
// A listed entry: its index, and a bit set where the pair does not touch (a contact that ends, or
// a pass-through pair that may separate).
constexpr std::uint32_t kApartBit = 1u << 31, kEntryBits = kApartBit - 1;
// Below this share of touching entries (at the last evaluation) the one-by-one loop is faster:
// most entries are far apart or two sleepers, and its branch on them predicts well. Either loop
// gives the same bits; only the time changes (bench/PAIR_KERNEL.md).
constexpr double kLaneShare = 0.15;

template <bool kRolling, bool kBreakage>
struct CommitPass {
  // A copy: through a reference, every store through a byte pointer would reload every pointer.
  const SphereArrays<kRolling, kBreakage> a;
  const std::uint32_t* part;
  PairState* hist;
  std::uint8_t* active;
  double wake_speed;
  RunningTally& sums;
  // Row sums of the block's rows [row0, row0 + kRows): the one-by-one loop's fi and ti.
  std::size_t row0 = 0;
  std::array<Vec3, kRows> fi{}, ti{};

  // A lane entry e of row i with its response o.
  [[gnu::always_inline]] void applyLane(std::uint32_t e, std::size_t i, const PairOut<double>& o) {
    const auto& [n, x, v, w, r, m, im, ii, mat, f, tq, pairs, nm, dt, zz, brk, load, maxw, maxp, rt] = a;
    double &damp_J = sums.damp_J, &fric_J = sums.fric_J, &max_ov = sums.max_ov, &integ_J = sums.integ_J;
    const std::uint32_t j = part[e];
    const double ri = r[i], rj = r[j];
    const PairCoefficients& pc = pairs[mat[i] * nm + mat[j]];
    const Vec3 nrm(o.nrm.x, o.nrm.y, o.nrm.z);
    // A body hitting a sleeper, or leaving one it held up, wakes it.
    if (zz && (zz[i] | zz[j]) && std::abs(o.vn) > wake_speed) zz[i] = zz[j] = 0, ++sums.wake_ups;
    integ_J += o.integration_J;
    [[maybe_unused]] const double fd_old_n = kBreakage && active[e] ? hist[e].damping_force_N.dot(nrm) : 0.0;
    damp_J -= o.damping_term_J;
    fric_J += o.friction_term_J;
    PairState& h = hist[e];
    h.spring_m = Vec3(o.spring_m.x, o.spring_m.y, o.spring_m.z);
    h.damping_force_N = Vec3(o.damping_force_N.x, o.damping_force_N.y, o.damping_force_N.z);
    h.spring_force_N = Vec3(o.spring_force_N.x, o.spring_force_N.y, o.spring_force_N.z);
    h.spring_energy_J = o.spring_energy_J;
    active[e] = 1;
    if (o.delta > max_ov * std::min(ri, rj)) {
      max_ov = o.delta / std::min(ri, rj);
      sums.ov_i = static_cast<std::int64_t>(i), sums.ov_j = j;
    }
    ++sums.awake_contacts;
    sphere_pairs::applyPair<kRolling, kBreakage>(a, i, j, pc, a.x[i], nrm, Vec3(o.fj.x, o.fj.y, o.fj.z),
                                                 Vec3(o.nxft.x, o.nxft.y, o.nxft.z), o.ai, o.aj, o.r_eff, o.fn, o.vn, o.cn,
                                                 o.delta, fd_old_n, fi[i - row0], ti[i - row0]);
  }

  // The block's listed entries in list order; the lane entries' responses kLanes at a time (a
  // short last group repeats its last entry in the unused lanes). Returns the number of entries
  // applied: all of them, or those up to one that woke a sleeper (the listing skipped pairs of two
  // sleepers, so the rest of the block must then go one by one).
  std::size_t run(const std::uint32_t* es, const std::uint32_t* is, std::size_t cnt) {
    constexpr int kL = lanes::kLanes;
    constexpr std::size_t kWindow = 16;  // listed entries looked at for one group
    const std::uint64_t wake_ups = sums.wake_ups;
    std::size_t k = 0;
    while (k < cnt) {
      std::uint32_t ge[kL], gi[kL];
      bool lane[kWindow];
      int m = 0;
      std::size_t q = k;
      for (; q < cnt && m < kL && q - k < kWindow; ++q) {
        const std::uint32_t e = es[q] & kEntryBits;
        // Ordinary touching pairs; contacts that end and pass-through pairs go one by one.
        lane[q - k] = (es[q] & kApartBit) == 0 && active[e] < NeighborList::kPassThrough;
        if (lane[q - k]) ge[m] = e, gi[m] = is[q], ++m;
      }
      std::array<PairOut<double>, kL> out;
      if (m > 0) {
        for (int p = m; p < kL; ++p) ge[p] = ge[m - 1], gi[p] = gi[m - 1];
        lanes::respondGroup({a.x, a.v, a.w, a.r, a.im, a.mat, a.pairs, a.nm, part, hist, active}, ge, gi, a.dt, out.data());
      }
      int g = 0;
      for (std::size_t p = k; p < q; ++p) {
        const std::uint32_t e = es[p] & kEntryBits, i = is[p];
        if (lane[p - k])
          applyLane(e, i, out[static_cast<std::size_t>(g++)]);
        else
          sphere_pairs::pairEntries<kRolling, kBreakage, true>(a, part, hist, active, wake_speed, sums, i, e, e + 1, fi[i - row0],
                                                               ti[i - row0]);
        if (sums.wake_ups != wake_ups) [[unlikely]]
          return p + 1;
      }
      k = q;
    }
    return cnt;
  }
};
}  // namespace

template <bool kRolling, bool kBreakage, bool kCommit>
void spherePairForces(ParticleStore& store, NeighborList& nl, const EngineColumns& cols, const ContactSetup& setup,
                      const StepContext& step, ContactTally& t) {
  NeighborList::ForceScratch& scratch = nl.forceScratch();
  if (!kCommit || scratch.sparse || nl.pairs() >= kApartBit) {  // (2^31 entries: the listing's bit would be an index bit)
    const std::size_t awake_before = t.awake_contacts;
    spherePairForcesOneByOne<kRolling, kBreakage, kCommit>(store, nl, cols, setup, step, t);
    if constexpr (kCommit)
      scratch.sparse = static_cast<double>(t.awake_contacts - awake_before) < kLaneShare * static_cast<double>(nl.pairs());
  } else {
    const SphereArrays<kRolling, kBreakage> arrays(store, cols, setup, step);
    RunningTally sums = RunningTally::from(t);
    CommitPass<kRolling, kBreakage> pass{
        arrays, nl.partners().data(), nl.history().data(), nl.active().data(), step.wake_speed_m_s, sums};
    const std::uint32_t* off = nl.offsets().data();
    const std::uint32_t* part = nl.partners().data();
    const std::uint8_t* active = nl.active().data();
    const Vec3* x = arrays.x;
    const double* r = arrays.r;
    const std::uint8_t* zz = arrays.zz;
    std::size_t cnt = 0;
    std::uint64_t wake_ups_before = sums.wake_ups;
    const auto runBlock = [&](std::size_t row_end) {
      std::fill(pass.fi.begin(), pass.fi.begin() + static_cast<std::ptrdiff_t>(row_end - pass.row0), Vec3::Zero());
      std::fill(pass.ti.begin(), pass.ti.begin() + static_cast<std::ptrdiff_t>(row_end - pass.row0), Vec3::Zero());
      const std::uint32_t* es = scratch.entries.data();
      const std::uint32_t* is = scratch.rows.data();
      const std::size_t done = pass.run(es, is, cnt);
      if (done < cnt || (done > 0 && arrays.zz && sums.wake_ups != wake_ups_before)) {
        // A sleeper woke at the done-th entry: the rest of the block one by one from there.
        const std::size_t i0 = is[done - 1];
        for (std::size_t i = i0; i < row_end; ++i) {
          const std::uint32_t from = i == i0 ? (es[done - 1] & kEntryBits) + 1 : off[i];
          sphere_pairs::pairEntries<kRolling, kBreakage, true>(arrays, part, pass.hist, pass.active, pass.wake_speed, sums, i,
                                                               from, off[i + 1], pass.fi[i - pass.row0], pass.ti[i - pass.row0]);
        }
      }
      for (std::size_t i = pass.row0; i < row_end; ++i) {
        arrays.f[i] += pass.fi[i - pass.row0];
        arrays.tq[i] += pass.ti[i - pass.row0];
      }
      pass.row0 = row_end;
      cnt = 0;
      wake_ups_before = sums.wake_ups;
    };
    // Listed: pairs that touch or hold state; never pairs with a polyhedron (polyhedral_contacts.cpp).
    for (std::size_t i = 0; i < arrays.n; ++i) {
      const std::size_t row_len = off[i + 1] - off[i];
      if (cnt + row_len > scratch.entries.size()) scratch.resize(cnt + row_len + kBlock);
      std::uint32_t* es = scratch.entries.data();
      std::uint32_t* is = scratch.rows.data();
      const Vec3 xi = x[i];
      const double ri = r[i];
      const bool asleep_i = zz && zz[i];
      for (std::uint32_t e = off[i]; e < off[i + 1]; ++e) {
        const std::uint32_t j = part[e];
        // Two sleepers: nothing moves, nothing changes, unless an entry before this one wakes
        // one of them (then the rest of the block goes one by one, runBlock).
        if (asleep_i && zz[j]) continue;
        const double rsum = ri + r[j];
        const std::uint8_t s = active[e];
        const bool touching = !((x[j] - xi).squaredNorm() >= rsum * rsum);
        const bool keep = (s != NeighborList::kShapePair) & (touching | (s != 0));
        es[cnt] = e | (touching ? 0u : kApartBit);
        is[cnt] = static_cast<std::uint32_t>(i);
        cnt += static_cast<std::size_t>(keep);
      }
      if (cnt >= kBlock || i + 1 - pass.row0 == kRows) runBlock(i + 1);
    }
    if (pass.row0 < arrays.n) runBlock(arrays.n);
    scratch.sparse = static_cast<double>(sums.awake_contacts - t.awake_contacts) < kLaneShare * static_cast<double>(nl.pairs());
    sums.writeTo(t);
  }
}

#define ROCKSWEEP_SPHERE_PAIR_PASS(R, B, C)                                                                         \
  template void spherePairForces<R, B, C>(ParticleStore&, NeighborList&, const EngineColumns&, const ContactSetup&, \
                                          const StepContext&, ContactTally&);
ROCKSWEEP_SPHERE_PAIR_PASS(false, false, false)
ROCKSWEEP_SPHERE_PAIR_PASS(true, false, false)
ROCKSWEEP_SPHERE_PAIR_PASS(false, false, true)
ROCKSWEEP_SPHERE_PAIR_PASS(true, false, true)
ROCKSWEEP_SPHERE_PAIR_PASS(false, true, true)
ROCKSWEEP_SPHERE_PAIR_PASS(true, true, true)
#undef ROCKSWEEP_SPHERE_PAIR_PASS

}  // namespace rocksweep::engine
