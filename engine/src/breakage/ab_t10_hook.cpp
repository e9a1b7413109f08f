// The Ab-T10 particle-replacement hook: per-particle impact energy and strength, when a particle
// breaks, and the result keys. One event (breakage_event.cpp) turns a parent into fragments.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/scene_facts.hpp>
#include <rocksweep/engine/breakage/breakage_bound.hpp>
#include <rocksweep/engine/breakage/breakage_event.hpp>
#include <rocksweep/engine/breakage/breakage_factory.hpp>
#include <rocksweep/engine/breakage/fragment_launch.hpp>
#include <rocksweep/engine/breakage/psd.hpp>
#include <rocksweep/engine/breakage/random.hpp>
#include <rocksweep/engine/contact_law.hpp>

namespace rocksweep::engine {
namespace {

using namespace breakage;

bool hasPolyhedra(const nlohmann::json& scene) {
  const auto polyhedral = [](const nlohmann::json& body) {
    return body.contains("shape") && body.at("shape").value("type", "sphere") != "sphere";
  };
  if (scene.contains("block") && polyhedral(scene.at("block"))) return true;
  if (scene.contains("particles"))
    for (const auto& q : scene.at("particles"))
      if (polyhedral(q)) return true;
  return false;
}

class AbT10Hook final : public BreakageHook {
 public:
  AbT10Hook(BreakageParams params, const BreakageContext& ctx)
      : events_(std::move(params), ctx),
        p_(events_.params()),
        rng_(ctx.rng),
        has_ground_(ctx.has_ground),
        ground_z_(ctx.ground_z_m),
        gravity_(ctx.gravity_m_s2),
        slope_(ctx.gravity.tilted()),
        block_diameter_(ctx.initial_block_diameter_m),
        materials_(ctx.materials),
        pairs_(ctx.pairs),
        ground_material_(ctx.ground_material) {
    if (ctx.scene && p_.fracture_energy == FractureEnergy::kSurface && p_.polyhedral_fragments && hasPolyhedra(*ctx.scene))
      throw common::InputError(
          "$.breakage.fracture_energy",
          "\"surface\" needs sphere fragments: a polyhedral parent is unloaded before it is cut, so its crack "
          "area is not known in time; set breakage.fragment_shape to \"sphere\" or fracture_energy to \"threshold\"");
    if (ctx.scene && ctx.scene->contains("output")) {
      const auto& out = ctx.scene->at("output");
      if (out.contains("counts_above_volume_m3")) counts_above_ = out.at("counts_above_volume_m3").get<std::vector<double>>();
    }
  }

  void initialize(BreakageHost& host) override {
    ParticleStore& s = host.particles();
    col_.strength = s.addColumn("breakage_strength", 1.0);
    col_.e_cum = s.addColumn("breakage_e_cum_J_kg", 0.0);
    col_.e_max = s.addColumn("breakage_e_max_J_kg", 0.0);
    col_.e_prev = s.addColumn("breakage_e_prev_J_kg", 0.0);
    col_.origin = s.addColumn("breakage_block_material", 0.0);
    col_.doomed_at = s.addColumn("breakage_doomed_at_s", kNotDoomed);
    col_.doom_cap = s.addColumn("breakage_doom_cap_s", 0.0);
    col_.episode_start = s.addColumn("breakage_episode_start_s", 0.0);
    col_.quiet_steps = s.addColumn("breakage_quiet_steps", kEpisodeGapSteps);
    const auto strength = s.column(col_.strength);
    const auto origin = s.column(col_.origin);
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
    events_.setBlockDiameter(block_diameter_);
    d_min_ = events_.minSize();
    launch_.initialize(host, col_);
  }

  void afterMotion(BreakageHost& host, double time_s) override {
    launch_.track(host, time_s, events_.totals(), [&](std::size_t i) { return mayStillBreak(i, host); });
  }

  void afterStep(BreakageHost& host, const BreakageStepData& step) override {
    ParticleStore& s = host.particles();
    const std::size_t n = s.size();
    const auto m = s.mass();
    const auto breakable = s.breakable();
    const auto e_cum = s.column(col_.e_cum);
    const auto e_max = s.column(col_.e_max);
    const auto e_prev = s.column(col_.e_prev);
    const auto strength = s.column(col_.strength);
    const auto doomed_at = s.column(col_.doomed_at);
    const auto doom_cap = s.column(col_.doom_cap);
    const auto episode_start = s.column(col_.episode_start);
    const auto quiet = s.column(col_.quiet_steps);
    std::vector<std::size_t> ready;
    std::vector<double> probability;
    for (std::size_t i = 0; i < n; ++i) {
      const double w = step.loading_work_J[i];
      const bool doomed = doomed_at[i] != kNotDoomed;
      if (!(w > 0.0) && e_prev[i] == 0.0 && e_max[i] == 0.0 && !doomed) continue;
      // The loading episode goes on while some contact loaded the particle within the last
      // kEpisodeGapSteps steps: a particle pressed between two bodies rattles, and at each turn
      // no contact loads it for a step. e_c: its specific loading work since the episode began.
      quiet[i] = w > 0.0 ? 0.0 : quiet[i] + 1.0;
      const bool episode_over = quiet[i] >= kEpisodeGapSteps || step.episodes_end;
      const double e_c = episode_over ? 0.0 : e_prev[i] + w / m[i];
      if (w > 0.0 && e_prev[i] == 0.0) episode_start[i] = step.time_s - step.dt_s;
      const double d = diameter(s, i);
      CumulativeEnergy state{e_cum[i], e_max[i], e_prev[i]};
      state.update(e_c, minSpecificEnergy(p_.rule, d));
      const bool grew = state.e_cum_J_kg > e_cum[i];
      e_cum[i] = state.e_cum_J_kg, e_max[i] = state.e_max_J_kg, e_prev[i] = state.e_prev_J_kg;
      if (s.generation()[i] == 0 && breakable[i]) max_initial_e_cum_ = std::max(max_initial_e_cum_, e_cum[i]);
      if (!breakable[i]) continue;
      // e_cum holds the excess over E_min summed over loading episodes (Vogel-Peukert k (E - E_min)),
      // so P = 1 - exp(-S (d/d_ref) e_cum): add E_min back before the rule subtracts it.
      if (!doomed && !grew) continue;
      const double prob = breakageProbability(p_.rule, d, e_cum[i] + minSpecificEnergy(p_.rule, d));
      if (!doomed) {
        if (!(prob > strength[i])) continue;
        if (!canBreak(d, d_min_)) {
          // Too small for two fragments above d_min: it stays a particle (LIGGGHTS-PFM's
          // min_break_rad rule); its mass stays resolved.
          ++resolution_limit_hits_;
          strength[i] = 2.0;  // counted once: P never exceeds 1
          continue;
        }
        if (p_.t10_rule == T10Rule::kStrength) {
          ready.push_back(i), probability.push_back(strength[i]);
          continue;
        }
        doomed_at[i] = step.time_s;
        // An episode that goes on (slow, many-contact loading) ends at the latest when it has
        // lasted twice as long as it had when the particle was doomed (and one collision time).
        doom_cap[i] = std::max(doomCap(host, i), step.time_s - episode_start[i]);
      }
      // Episode rule: it breaks once its loading episode is over (no loading work: the largest
      // overlap is past), or at the cap above, with t10 = A P(e_cum) of the whole episode: the
      // progeny no longer depends on the step.
      // Once P is within 1 % of 1, t10 is within 1 % of A: waiting for the end of the episode
      // changes nothing but how deep the particle is pressed (a chip under a falling block).
      if (episode_over || prob >= kSaturatedProbability || step.time_s - doomed_at[i] >= doom_cap[i])
        ready.push_back(i), probability.push_back(prob);
    }
    if (ready.empty()) return;
    events_.execute(host, step, ready, probability, col_);
  }

  bool mayStillBreak(std::size_t i, const BreakageHost& host) const override {
    const ParticleStore& s = host.particles();
    if (!s.breakable()[i]) return false;
    const double d = diameter(s, i);
    if (!canBreak(d, d_min_)) return false;
    if (has_ground_ && slope_) return true;  // an infinite slope bounds nothing (docs/MODEL.md §8, Slope)
    const double m = s.mass()[i];
    double e = 0.5 * s.velocity()[i].squaredNorm() + 0.5 * s.angularVelocity()[i].squaredNorm() / (s.invInertia()[i] * m);
    if (has_ground_) e += gravity_ * std::max(0.0, s.position()[i].z() - s.radius()[i] - ground_z_);
    return e > minSpecificEnergy(p_.rule, d);
  }

  bool noFurtherBreakage(const BreakageHost& host, const StopCheck& check) const override {
    const ParticleStore& s = host.particles();
    // On a slope nothing is bounded (mayStillBreak); polyhedra keep the per-particle rule.
    if (!has_ground_ || slope_ || !pairs_ || s.hasPolyhedra()) return BreakageHook::noFurtherBreakage(host, check);
    const auto doomed_at = s.column(col_.doomed_at);
    const auto e_prev = s.column(col_.e_prev);
    std::vector<BreakState> state(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double d = diameter(s, i);
      const bool can = s.breakable()[i] && canBreak(d, d_min_);
      state[i] = {can ? minSpecificEnergy(p_.rule, d) : std::numeric_limits<double>::infinity(), e_prev[i],
                  doomed_at[i] != kNotDoomed};
    }
    stop_blocker_ = boundFutureBreakage(host, state, {pairs_, ground_material_, gravity_, ground_z_}, check, stop_hint_);
    bound_checked_ = true;
    return stop_blocker_ == StopBlocker::kNone;
  }

  bool anyCanBreak(double available_J, const BreakageHost& host) const override {
    const ParticleStore& s = host.particles();
    const auto doomed_at = s.column(col_.doomed_at);
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (!s.breakable()[i]) continue;
      if (doomed_at[i] != kNotDoomed) return true;
      const double d = diameter(s, i);
      if (canBreak(d, d_min_) && s.mass()[i] * minSpecificEnergy(p_.rule, d) < available_J) return true;
    }
    return false;
  }

  void writeResult(nlohmann::json& result, const BreakageHost& host) const override {
    const ParticleStore& s = host.particles();
    const auto origin = s.column(col_.origin);
    std::vector<SizedMass> pieces;
    nlohmann::json frags = nlohmann::json::array();
    double fragment_mass = 0.0, largest = 0.0, smallest = std::numeric_limits<double>::infinity();
    struct Piece {
      double first, second;  // volume, mass
      std::size_t index;
    };
    std::vector<Piece> vm;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (origin[i] != 1.0) continue;
      const double vol = s.mass()[i] / density(s, i);
      vm.push_back({vol, s.mass()[i], i});
    }
    // (The order of equal masses depends only on the comparisons: the index rides along.)
    std::sort(vm.begin(), vm.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    const EventTotals& t = events_.totals();
    const bool broke = t.events > 0;  // a scene with no event gets no launch or shape keys
    std::vector<std::size_t> final_pieces;
    for (const auto& [vol, mass, index] : vm) {
      const double d = common::equivalentDiameter_m(vol);
      frags.push_back({{"volume_m3", vol}, {"mass_kg", mass}, {"diameter_m", d}});
      if (broke) launch_.addFragmentKeys(frags.back(), host, index), final_pieces.push_back(index);
      pieces.push_back({d, mass});
      fragment_mass += mass;
      largest = std::max(largest, mass);
      smallest = std::min(smallest, d);
    }
    double fines_mass = 0.0;
    for (const FinesRecord& f : t.fines) fines_mass += f.mass_kg;
    result["fragments"] = std::move(frags);
    result["n_fragments"] = vm.size();
    result["fines_mass_kg"] = fines_mass;
    result["breakage_events"] = t.events;
    result["fines_mass_by_cause_kg"] = {
        {"below_d_min", t.fines_below_d_min_kg}, {"fragment_cap", t.fines_cap_kg}, {"trapped", t.fines_trapped_kg}};
    result["resolved_mass_fraction"] = initial_mass_ > 0.0 ? fragment_mass / initial_mass_ : 1.0;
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
    const MassPassing passing(pieces, t.fines, p_.family);
    nlohmann::json psd = nlohmann::json::array();
    for (int k = 0; k < kPsdPoints; ++k) {
      const double size = low * std::pow(top / low, static_cast<double>(k) / (kPsdPoints - 1));
      psd.push_back({{"size_m", size}, {"passing", passing.passing(size)}});
    }
    result["psd"] = std::move(psd);
    // The product's t_n (percent passing d_block / n), the drop-weight test's fineness family.
    nlohmann::json tn = nlohmann::json::object();
    for (int n : {2, 4, 10, 25, 50, 75}) tn["t" + std::to_string(n)] = 100.0 * passing.passing(top / n);
    result["product_tn_pct"] = std::move(tn);
    const double d50 = passing.sizeAt(0.5, low * 1e-3, top);
    result["d50_m"] = d50;
    result["d50_resolved"] = d50 >= d_min_;
    const double mass_error = initial_mass_ > 0.0 ? std::abs(fragment_mass + fines_mass - initial_mass_) / initial_mass_ : 0.0;
    nlohmann::json causes = nlohmann::json::object();
    for (const auto& [name, joules] : t.energyItems()) causes[name] = joules;
    result["energy"]["breakage_by_cause_J"] = std::move(causes);
    result["energy"]["breakage_itemisation_error"] = t.itemisation_error;
    result["breakage"] = {{"d_min_m", d_min_},
                          {"t10_rule", p_.t10_rule == T10Rule::kEpisode ? "episode" : "strength"},
                          {"fracture_energy", p_.fracture_energy == FractureEnergy::kThreshold ? "threshold"
                                              : p_.fracture_energy == FractureEnergy::kSurface ? "surface"
                                                                                               : "none"},
                          {"crack_area_m2", t.crack_area_m2},
                          {"fragment_velocity_factor", p_.fragment_velocity_factor},
                          {"mass_balance_error", mass_error},
                          {"resolution_limit_hits", resolution_limit_hits_},
                          {"merged_cells", t.merged_cells},
                          {"trapped_fragments_to_fines", t.trapped},
                          {"audit_corrections", t.audit_corrections},
                          {"audit_max_excess_rel", t.audit_max_excess_rel},
                          {"fracture_energy_unpaid_J", t.fracture_unpaid_J},
                          {"unloaded_contacts", t.unloaded_contacts},
                          {"crushed_particles", t.pinned},
                          {"chain_relaxed_partners", t.chain_partners},
                          {"max_chain_shift_m", t.max_chain_shift_m},
                          {"backed_partners", t.backed_partners},
                          {"virtual_damping_J", t.virtual_damping_J},
                          {"max_event_momentum_error_rel", t.max_momentum_error_rel},
                          {"max_event_angular_momentum_error_rel", t.max_angular_momentum_error_rel},
                          {"fines_momentum_kg_m_s", {t.fines_momentum.x(), t.fines_momentum.y(), t.fines_momentum.z()}},
                          {"fines_angular_momentum_kg_m2_s",
                           {t.fines_angular_momentum.x(), t.fines_angular_momentum.y(), t.fines_angular_momentum.z()}},
                          {"max_push_out_m", t.max_push_m},
                          {"min_proxy_radius_fraction", t.min_proxy_fraction},
                          {"mean_tessellation_fit_error", t.events ? t.fit_error_sum / static_cast<double>(t.events) : 0.0},
                          {"cascade_generations", t.max_generation},
                          {"first_event_time_s", t.first_event_s},
                          {"last_event_time_s", t.last_event_s},
                          {"max_t10_pct", t.max_t10_pct},
                          {"max_initial_e_cum_J_kg", max_initial_e_cum_}};
    if (broke)
      if (nlohmann::json launch = launch_.block(host, final_pieces, t); !launch.is_null()) result["launch"] = std::move(launch);
    if (bound_checked_) result["breakage"]["stop_blocker"] = toString(stop_blocker_);
    if (t.polyhedral_events > 0) {  // only in scenes with polyhedra: a sphere scene's result is unchanged
      result["breakage"]["polyhedral_events"] = t.polyhedral_events;
      result["breakage"]["small_cells_to_fines"] = t.small_cells;
      result["breakage"]["room_shrunk_cells"] = t.room_shrunk_cells;
      result["breakage"]["min_room_scale"] = t.min_room_scale;
      result["breakage"]["driven_crushes"] = t.driven_crushes;
    }
  }

 private:
  static constexpr double kNotDoomed = -1.0;
  static constexpr double kSaturatedProbability = 0.99;
  static constexpr double kEpisodeGapSteps = 5.0;
  static constexpr int kPsdPoints = 41;

  double diameter(const ParticleStore& s, std::size_t i) const {
    return common::equivalentDiameter_m(s.mass()[i], density(s, i));
  }
  double density(const ParticleStore& s, std::size_t i) const {
    return (*materials_)[static_cast<std::size_t>(s.material()[i])].density_kg_m3;
  }
  // One Hertz collision time of the particle against its own material at its present speed
  // (it was doomed mid-loading, so the rest of the episode is shorter): after that the event
  // happens even if some contact still loads it (slow, many-contact loading).
  double doomCap(const BreakageHost& host, std::size_t i) const {
    const ParticleStore& s = host.particles();
    const int mat = s.material()[i];
    const Material& mt = host.materials()[static_cast<std::size_t>(mat)];
    const double e_star = 1.0 / (2.0 * mt.compliance_1_Pa());
    const double speed = std::max(s.velocity()[i].norm(), 1e-3);
    return std::min(hertzCollisionTime_s(0.5 * s.mass()[i], 0.5 * s.radius()[i], e_star, speed), 1.0);
  }

  BreakageEvents events_;
  FragmentLaunch launch_;
  const BreakageParams& p_;
  std::mt19937_64* rng_;
  bool has_ground_;
  double ground_z_, gravity_;
  bool slope_;
  double block_diameter_, d_min_ = 0.0;
  const std::vector<Material>* materials_ = nullptr;
  const PairTable* pairs_ = nullptr;
  int ground_material_ = 0;
  mutable StopBlocker stop_blocker_ = StopBlocker::kNone;  // what kept the last stop check from holding
  mutable bool bound_checked_ = false;
  mutable std::size_t stop_hint_ = 0;  // the particle that blocked the last stop check
  std::vector<double> counts_above_;
  BreakageColumns col_;
  double initial_mass_ = 0.0;
  std::size_t resolution_limit_hits_ = 0;
  double max_initial_e_cum_ = 0.0;  // largest e_cum an initial particle reached (calibration)
};

}  // namespace

std::unique_ptr<BreakageHook> makeBreakageHook(const nlohmann::json& breakage_block, const BreakageContext& ctx) {
  return std::make_unique<AbT10Hook>(parseBreakageParams(breakage_block), ctx);
}

}  // namespace rocksweep::engine
