// The Ab-T10 particle-replacement hook: per-particle impact energy and strength, breakage
// events (Laguerre fragments as sphere proxies), the per-event energy audit and the result keys.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include <Eigen/Geometry>

#include <rocksweep/engine/breakage/ab_t10.hpp>
#include <rocksweep/engine/breakage/breakage_factory.hpp>
#include <rocksweep/engine/breakage/fragment_placement.hpp>
#include <rocksweep/engine/breakage/fragmentation.hpp>
#include <rocksweep/engine/breakage/psd.hpp>
#include <rocksweep/engine/breakage/random.hpp>

namespace rocksweep::engine {
namespace {

using namespace breakage;

class AbT10Hook final : public BreakageHook {
 public:
  AbT10Hook(BreakageParams params, const BreakageContext& ctx)
      : p_(std::move(params)), rng_(ctx.rng), has_ground_(ctx.has_ground), ground_z_(ctx.ground_z_m),
        gravity_(ctx.gravity_m_s2), block_diameter_(ctx.initial_block_diameter_m), materials_(ctx.materials) {
    d_min_ = effectiveMinSize(p_, block_diameter_);
    if (ctx.scene && ctx.scene->contains("output")) {
      const auto& out = ctx.scene->at("output");
      if (out.contains("counts_above_volume_m3"))
        counts_above_ = out.at("counts_above_volume_m3").get<std::vector<double>>();
    }
  }

  void initialize(BreakageHost& host) override {
    ParticleStore& s = host.particles();
    col_strength_ = s.addColumn("breakage_strength", 1.0);
    col_e_cum_ = s.addColumn("breakage_e_cum_J_kg", 0.0);
    col_e_max_ = s.addColumn("breakage_e_max_J_kg", 0.0);
    col_e_prev_ = s.addColumn("breakage_e_prev_J_kg", 0.0);
    col_origin_ = s.addColumn("breakage_block_material", 0.0);
    const auto strength = s.column(col_strength_);
    const auto origin = s.column(col_origin_);
    const auto breakable = s.breakable();
    for (std::size_t i = 0; i < s.size(); ++i) {
      strength[i] = uniform01(*rng_);
      // Block material: what was breakable at the start (a bed is not); fragments inherit it.
      origin[i] = breakable[i] ? 1.0 : 0.0;
      if (breakable[i]) initial_mass_ += s.mass()[i];
    }
    if (block_diameter_ <= 0.0)
      for (std::size_t i = 0; i < s.size(); ++i)
        if (breakable[i]) block_diameter_ = std::max(block_diameter_, 2.0 * s.radius()[i]);
  }

  void afterStep(BreakageHost& host, const BreakageStepData& step) override {
    ParticleStore& s = host.particles();
    const std::size_t n = s.size();
    const auto m = s.mass();
    const auto breakable = s.breakable();
    const auto e_cum = s.column(col_e_cum_);
    const auto e_max = s.column(col_e_max_);
    const auto e_prev = s.column(col_e_prev_);
    const auto strength = s.column(col_strength_);
    std::vector<std::size_t> candidates;
    std::vector<double> probability;
    for (std::size_t i = 0; i < n; ++i) {
      const double w = step.loading_work_J[i];
      if (!(w > 0.0) && e_prev[i] == 0.0 && e_max[i] == 0.0) continue;
      // e_c: specific loading work of the current loading episode (reset once no contact loads).
      const double e_c = w > 0.0 ? e_prev[i] + w / m[i] : 0.0;
      const double d = breakageDiameter(s, i);
      CumulativeEnergy state{e_cum[i], e_max[i], e_prev[i]};
      state.update(e_c, minSpecificEnergy(p_.rule, d));
      const bool grew = state.e_cum_J_kg > e_cum[i];
      e_cum[i] = state.e_cum_J_kg, e_max[i] = state.e_max_J_kg, e_prev[i] = state.e_prev_J_kg;
      if (s.generation()[i] == 0 && breakable[i]) max_initial_e_cum_ = std::max(max_initial_e_cum_, e_cum[i]);
      // A particle too small for two resolved fragments still breaks: it is crushed to fines
      // (breakCandidates). Otherwise a piece at the resolution limit wedged under a large one
      // could only be squeezed, without limit, until the overlap guard ends the run.
      if (!grew || !breakable[i]) continue;
      // e_cum holds the excess over E_min summed over loading episodes (Vogel-Peukert k (E - E_min)),
      // so P = 1 - exp(-S (d/d_ref) e_cum): add E_min back before the rule subtracts it.
      const double prob = breakageProbability(p_.rule, d, e_cum[i] + minSpecificEnergy(p_.rule, d));
      // The particle breaks when P reaches its strength U, so t10 = A U: the P after this step
      // overshoots U by up to one step's loading (at dt_fraction 0.2 the block's first step already
      // takes P from 0 to near 1), which made the progeny depend on the time step.
      if (prob > strength[i]) candidates.push_back(i), probability.push_back(strength[i]);
    }
    if (candidates.empty()) return;
    breakCandidates(host, step, candidates, probability);
  }

  bool mayStillBreak(std::size_t i, const BreakageHost& host) const override {
    const ParticleStore& s = host.particles();
    if (!s.breakable()[i]) return false;
    const double d = breakageDiameter(s, i);
    const double m = s.mass()[i];
    double e = 0.5 * s.velocity()[i].squaredNorm() + 0.5 * s.angularVelocity()[i].squaredNorm() / (s.invInertia()[i] * m);
    if (has_ground_) e += gravity_ * std::max(0.0, s.position()[i].z() - s.radius()[i] - ground_z_);
    return e > minSpecificEnergy(p_.rule, d);
  }

  void writeResult(nlohmann::json& result, const BreakageHost& host) const override {
    const ParticleStore& s = host.particles();
    const auto origin = s.column(col_origin_);
    std::vector<SizedMass> pieces;
    nlohmann::json frags = nlohmann::json::array();
    double fragment_mass = 0.0, largest = 0.0, smallest = std::numeric_limits<double>::infinity();
    std::vector<std::pair<double, double>> vm;  // (volume, mass)
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (origin[i] != 1.0) continue;
      const double vol = s.mass()[i] / density(host, i);
      vm.emplace_back(vol, s.mass()[i]);
    }
    std::sort(vm.begin(), vm.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    for (const auto& [vol, mass] : vm) {
      const double d = std::cbrt(6.0 * vol / std::numbers::pi);
      frags.push_back({{"volume_m3", vol}, {"mass_kg", mass}, {"diameter_m", d}});
      pieces.push_back({d, mass});
      fragment_mass += mass;
      largest = std::max(largest, mass);
      smallest = std::min(smallest, d);
    }
    double fines_mass = 0.0;
    for (const FinesRecord& f : fines_) fines_mass += f.mass_kg;
    result["fragments"] = std::move(frags);
    result["n_fragments"] = vm.size();
    result["fines_mass_kg"] = fines_mass;
    result["breakage_events"] = events_;
    result["crushed_to_fines"] = crushed_;
    result["fines_mass_by_cause_kg"] = {{"below_d_min", curve_fines_mass_}, {"crushed", crushed_mass_}, {"trapped", trapped_mass_}};
    result["largest_fragment_fraction"] = initial_mass_ > 0.0 ? largest / initial_mass_ : 0.0;
    nlohmann::json counts = nlohmann::json::array();
    for (double v : counts_above_) {
      std::size_t c = 0;
      for (const auto& e : vm) c += e.first > v ? 1 : 0;
      counts.push_back({{"volume_m3", v}, {"count", c}});
    }
    result["counts_above_volume"] = std::move(counts);
    const double top = block_diameter_ > 0.0 ? block_diameter_ : 1.0;
    const double low = std::min({d_min_ * 0.1, std::isfinite(smallest) ? smallest : top, top * 1e-3});
    nlohmann::json psd = nlohmann::json::array();
    for (const PsdPoint& q : massPassingCurve(pieces, fines_, p_.family, low, top, 41))
      psd.push_back({{"size_m", q.size_m}, {"passing", q.passing}});
    result["psd"] = std::move(psd);
    const double mass_error =
        initial_mass_ > 0.0 ? std::abs(fragment_mass + fines_mass - initial_mass_) / initial_mass_ : 0.0;
    result["breakage"] = {{"d_min_m", d_min_},
                          {"mass_balance_error", mass_error},
                          {"audit_max_excess_rel", audit_max_excess_},
                          {"audit_violations", audit_violations_},
                          {"audit_corrections", corrections_},
                          {"audit_max_excess_before_correction_rel", pre_max_excess_},
                          {"max_push_out_m", max_push_},
                          {"trapped_fragments_to_fines", trapped_},
                          {"min_proxy_radius_fraction", min_proxy_fraction_},
                          {"mean_tessellation_fit_error", events_ ? fit_error_sum_ / static_cast<double>(events_) : 0.0},
                          {"cascade_generations", max_generation_},
                          {"max_initial_e_cum_J_kg", max_initial_e_cum_}};
  }

 private:
  // Size that enters E_min(d) and P: the equal-volume diameter of the particle's mass (for a
  // fragment proxy the contact radius can be smaller than that).
  double breakageDiameter(const ParticleStore& s, std::size_t i) const {
    const double rho = (*materials_)[static_cast<std::size_t>(s.material()[i])].density_kg_m3;
    return std::cbrt(6.0 * s.mass()[i] / (std::numbers::pi * rho));
  }
  double density(const BreakageHost& host, std::size_t i) const {
    return host.materials()[static_cast<std::size_t>(host.particles().material()[i])].density_kg_m3;
  }
  // Below 2^{1/3} d_min no two fragments fit above d_min: all of the mass goes to fines, spread
  // with the event's progeny curve.
  BreakageOutcome crushToFines(double d, double mass, double probability) const {
    BreakageOutcome out;
    out.t10_pct = t10Percent(p_.rule, probability);
    out.fines = {mass, d, out.t10_pct, 1.0};
    return out;
  }
  double potential(double mass, double z) const { return mass * gravity_ * (z - (has_ground_ ? ground_z_ : 0.0)); }

  void breakCandidates(BreakageHost& host, const BreakageStepData& step, const std::vector<std::size_t>& all,
                       const std::vector<double>& all_prob) {
    ParticleStore& s = host.particles();
    // Two candidates within reach of each other's fragments (equal-volume spheres at the cells'
    // centroids poke out of the parent by up to their radius) would be placed blind to each other,
    // and a shared contact would enter both audits: the second waits for the next step (it is
    // still loaded then).
    std::vector<std::size_t> cand;
    std::vector<double> prob;
    const auto pos = s.position();
    for (std::size_t k = 0; k < all.size(); ++k) {
      bool clash = false;
      const double dk = breakageDiameter(s, all[k]);
      for (std::size_t c : cand)
        clash = clash || (pos[all[k]] - pos[c]).norm() < dk + breakageDiameter(s, c);
      if (!clash) cand.push_back(all[k]), prob.push_back(all_prob[k]);
    }
    struct Event {
      double e_before = 0.0, ke_before = 0.0, pe_parent = 0.0, push_pe = 0.0, parent_origin = 0.0;
      int generation = 0;
    };
    std::vector<Replacement> reps;
    std::vector<Event> ev;
    std::vector<std::vector<double>> fragment_masses;
    const auto x = s.position();
    const auto v = s.velocity();
    const auto w = s.angularVelocity();
    const auto rad = s.radius();
    for (std::size_t k = 0; k < cand.size(); ++k) {
      const std::size_t i = cand[k];
      const double d = breakageDiameter(s, i);
      Eigen::Vector3d dir = step.max_contact_point_m[i] - x[i];
      dir = dir.norm() > 0.0 ? Eigen::Vector3d(dir.normalized()) : Eigen::Vector3d(0, 0, -1);
      const bool resolvable = canBreak(d, d_min_);
      const BreakageOutcome out = resolvable ? fragmentParticle(p_, d_min_, d, s.mass()[i], dir, prob[k], *rng_)
                                             : crushToFines(d, s.mass()[i], prob[k]);
      if (!resolvable) ++crushed_;
      fit_error_sum_ += out.tessellation_fit_error;
      std::vector<Eigen::Vector3d> centroids;
      std::vector<double> r_eq;
      for (const Fragment& f : out.fragments) {
        centroids.push_back(x[i] + f.offset_m);
        r_eq.push_back(f.equivalent_radius_m);
      }
      // Bodies the parent passes through (its own siblings from an earlier event) are no obstacles:
      // its fragments pass through them too (BreakageHost::replace).
      const std::vector<std::size_t> through = host.passThroughPartners(i);
      std::vector<SphereObstacle> obstacles;
      for (std::size_t j = 0; j < s.size(); ++j) {
        if (j == i || std::binary_search(through.begin(), through.end(), j)) continue;
        if ((x[j] - x[i]).norm() < 0.5 * d + rad[j] + rad[i]) obstacles.push_back({x[j], rad[j]});
      }
      PlacementOptions popt;
      // Proxies at their cells' centroids with their equal-volume radii (true size and density),
      // overlapping siblings allowed; pushed out of other bodies by a full radius.
      popt.siblings_pass_through = true;
      popt.min_radius_fraction = 1.0;
      popt.container = SphereObstacle{x[i], 0.5 * d};
      popt.trapped_fraction = kTrappedFraction;
      const ProxyPlacement place = placeProxies(
          centroids, r_eq, obstacles, has_ground_ ? std::optional<double>(ground_z_) : std::nullopt, popt);
      max_push_ = std::max(max_push_, place.max_push_m);
      Event e;
      const std::size_t idx[1] = {i};
      e.ke_before = host.kineticEnergy_J(idx);
      e.e_before = e.ke_before + host.elasticEnergy_J(idx);
      e.pe_parent = potential(s.mass()[i], x[i].z());
      e.parent_origin = s.column(col_origin_)[i];
      e.generation = s.generation()[i] + 1;
      Replacement rep;
      rep.parent = i;
      rep.siblings_pass_through = true;
      std::vector<double> masses;
      for (std::size_t f = 0; f < out.fragments.size(); ++f) {
        if (place.trapped[f]) {
          // Pressed between the parent's remnant and an obstacle with no room for a proxy of
          // trapped_fraction r_eq: crushed where it sits (such a proxy would be many times denser
          // than rock and squeeze through its neighbours).
          if (e.parent_origin == 1.0) {
            fines_.push_back({out.fragments[f].mass_kg, 2.0 * r_eq[f], out.t10_pct, 1.0});
            trapped_mass_ += out.fragments[f].mass_kg;
          }
          ++trapped_;
          continue;
        }
        min_proxy_fraction_ = std::min(min_proxy_fraction_, place.radius_m[f] / r_eq[f]);
        ParticleInit pi;
        pi.position_m = place.position_m[f];
        // Rigid-body velocity of the parent where the proxy's mass now sits.
        const Eigen::Vector3d arm = place.position_m[f] - x[i];
        pi.velocity_m_s = p_.fragment_velocity_factor * (v[i] + w[i].cross(arm));
        pi.angular_velocity_rad_s = p_.fragment_velocity_factor * w[i];
        pi.radius_m = place.radius_m[f];
        pi.mass_kg = out.fragments[f].mass_kg;
        pi.material = s.material()[i];
        pi.generation = e.generation;
        pi.breakable = true;
        e.push_pe += potential(pi.mass_kg, pi.position_m.z()) - potential(pi.mass_kg, centroids[f].z());
        masses.push_back(pi.mass_kg);
        rep.fragments.push_back(pi);
      }
      if (e.parent_origin == 1.0) {
        fines_.push_back(out.fines);
        (resolvable ? curve_fines_mass_ : crushed_mass_) += out.fines.mass_kg;
      }
      reps.push_back(std::move(rep));
      ev.push_back(e);
      fragment_masses.push_back(std::move(masses));
    }
    const std::vector<std::vector<std::size_t>> idx = host.replace(reps);
    ParticleStore& s2 = host.particles();
    const auto strength = s2.column(col_strength_);
    const auto origin = s2.column(col_origin_);
    auto vel = s2.velocity();
    auto spin = s2.angularVelocity();
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const Event& e = ev[k];
      for (std::size_t j : idx[k]) {
        strength[j] = uniform01(*rng_);  // fresh strength for every fragment
        origin[j] = e.parent_origin;
      }
      // Audit: kinetic + elastic of the fragments (their contacts include the neighbours') must not
      // exceed the parent's kinetic + elastic before the event, less any potential energy the
      // push-out added. If it would, the fragments' velocities are scaled down.
      const double budget = e.e_before - std::max(0.0, e.push_pe);
      double ke = host.kineticEnergy_J(idx[k]);
      const double el = host.elasticEnergy_J(idx[k]);
      pre_max_excess_ = std::max(pre_max_excess_, (ke + el + std::max(0.0, e.push_pe) - e.e_before) / std::max(e.ke_before, 1e-300));
      if (ke + el > budget && ke > 0.0) {
        ++corrections_;
        const double lambda = std::sqrt(std::max(0.0, budget - el) / ke);
        for (std::size_t j : idx[k]) vel[j] *= lambda, spin[j] *= lambda;
        ke = host.kineticEnergy_J(idx[k]);
      }
      const double excess = (ke + el + std::max(0.0, e.push_pe) - e.e_before) / std::max(e.ke_before, 1e-300);
      audit_max_excess_ = std::max(audit_max_excess_, excess);
      if (excess > 1e-6) ++audit_violations_;
      double pe_after = 0.0;
      for (std::size_t j : idx[k]) pe_after += potential(s2.mass()[j], s2.position()[j].z());
      // Ledger: everything the event removed from the stored energy (fines' share included).
      host.addBreakageEnergy(e.e_before + e.pe_parent - (ke + el + pe_after));
      max_generation_ = std::max(max_generation_, e.generation);
    }
    events_ += idx.size();
  }

  BreakageParams p_;
  std::mt19937_64* rng_;
  bool has_ground_;
  double ground_z_, gravity_, block_diameter_, d_min_ = 0.0;
  const std::vector<Material>* materials_ = nullptr;
  std::vector<double> counts_above_;
  std::size_t col_strength_ = 0, col_e_cum_ = 0, col_e_max_ = 0, col_e_prev_ = 0, col_origin_ = 0;
  double initial_mass_ = 0.0;
  std::vector<FinesRecord> fines_;
  static constexpr double kTrappedFraction = 0.5;
  std::size_t events_ = 0, audit_violations_ = 0, corrections_ = 0, crushed_ = 0, trapped_ = 0;
  double min_proxy_fraction_ = 1.0, trapped_mass_ = 0.0, crushed_mass_ = 0.0, curve_fines_mass_ = 0.0;
  double audit_max_excess_ = 0.0, max_push_ = 0.0, fit_error_sum_ = 0.0;
  double max_initial_e_cum_ = 0.0;  // largest e_cum an initial particle reached (calibration)
  double pre_max_excess_ = -std::numeric_limits<double>::infinity();  // audit excess before the velocity correction
  int max_generation_ = 0;
};

}  // namespace

std::unique_ptr<BreakageHook> makeBreakageHook(const nlohmann::json& breakage_block, const BreakageContext& ctx) {
  return std::make_unique<AbT10Hook>(parseBreakageParams(breakage_block), ctx);
}

}  // namespace rocksweep::engine
