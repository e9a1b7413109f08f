#pragma once
// One step's breakage events (docs/MODEL.md §6): the parents' contacts are virtually unloaded,
// each parent is cut into Laguerre cells, the cells become fragments that leave with the parent's
// rigid-body motion, and every joule the events remove from the stored energy is booked under
// its cause.
#include <cstddef>
#include <random>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <rocksweep/engine/breakage/fragmentation.hpp>
#include <rocksweep/engine/breakage_hook.hpp>
#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine::breakage {

// Handles of the hook's per-particle columns (ParticleStore::addColumn).
struct BreakageColumns {
  std::size_t strength = 0, e_cum = 0, e_max = 0, e_prev = 0, origin = 0, doomed_at = 0, doom_cap = 0, episode_start = 0,
              quiet_steps = 0;
  std::vector<std::size_t> inherited;  // columns every fragment copies from its parent (fragment_launch.hpp)
};

// Everything the events of a run did, for the result.
struct EventTotals {
  std::size_t events = 0, merged_cells = 0, trapped = 0, audit_corrections = 0, unloaded_contacts = 0;
  std::vector<FinesRecord> fines;  // of the block material, spread with their curves in the PSD
  double fines_below_d_min_kg = 0.0, fines_cap_kg = 0.0, fines_trapped_kg = 0.0;
  // Energy items, J (> 0: removed from the stored energy). They sum to the ledger's breakage_J.
  double fracture_J = 0.0, tangential_elastic_J = 0.0, fines_kinetic_J = 0.0, fines_potential_J = 0.0;
  double proxy_spin_J = 0.0, velocity_factor_J = 0.0, push_out_J = 0.0, new_contact_elastic_J = 0.0, audit_J = 0.0;
  double crushing_J = 0.0;
  double crack_area_m2 = 0.0;  // new crack area of the sphere events (cells' cuts + fines at d_min)                      //
                               // pinned particles: contact energy spent crushing them
  std::size_t pinned = 0, backed_partners = 0;  // unloadings that pinned the particle; held partners
  std::size_t chain_partners = 0;               // partners relaxed as a crushed chain unloaded
  double max_chain_shift_m = 0.0;
  double itemisation_error = 0.0;  // max over steps |measured - sum of items| / stored energy
  double fracture_unpaid_J = 0.0, virtual_damping_J = 0.0, audit_max_excess_rel = 0.0;
  double max_momentum_error_rel = 0.0, max_angular_momentum_error_rel = 0.0;
  Eigen::Vector3d fines_momentum{0, 0, 0}, fines_angular_momentum{0, 0, 0};
  double max_push_m = 0.0, min_proxy_fraction = 1.0, fit_error_sum = 0.0, max_t10_pct = 0.0;
  double first_event_s = -1.0, last_event_s = -1.0;  // simulated times (-1: none yet)
  int max_generation = 0;
  // Polyhedral parents cut into polyhedral cells (docs/POLYHEDRA.md §9).
  std::size_t polyhedral_events = 0, small_cells = 0;
  std::size_t room_shrunk_cells = 0;  // cells shrunk to the room their parent's contacts left
  std::size_t driven_crushes = 0;     // crushed because the replay drove energy into them
  double min_room_scale = 1.0;

  std::vector<std::pair<std::string, double>> energyItems() const;
};

class BreakageEvents {
 public:
  BreakageEvents(BreakageParams params, const BreakageContext& ctx);
  const BreakageParams& params() const { return p_; }
  void setBlockDiameter(double d_m);
  double minSize() const { return d_min_; }
  const EventTotals& totals() const { return t_; }

  // Breaks the particles at `ready` (current indices) with breakage probabilities `probability`
  // (t10 = A P). Two candidates within reach of each other's fragments wait: the second breaks in
  // a later step (it stays doomed).
  void execute(BreakageHost& host, const BreakageStepData& step, const std::vector<std::size_t>& ready,
               const std::vector<double>& probability, const BreakageColumns& col);

 private:
  // One event before the engine replaces the parent.
  struct Pending {
    std::size_t parent = 0;
    double mass_kg = 0.0, inertia_kg_m2 = 0.0, origin = 0.0;
    Eigen::Vector3d x{0, 0, 0}, v{0, 0, 0}, w{0, 0, 0};  // v after the virtual unloading
    double fines_kg = 0.0;                               // curve + cap + trapped
    int generation = 0;
    double items_J = 0.0;           // the event's energy items before the audit
    std::vector<double> inherited;  // the parent's values of BreakageColumns::inherited
    // A polyhedral parent: its spin angular momentum and kinetic energy (world), and what its
    // fines carry (the conservation check of the event).
    bool polyhedral = false;
    Eigen::Vector3d spin_L{0, 0, 0}, fines_p{0, 0, 0}, fines_L{0, 0, 0};
    double kinetic_J = 0.0;
  };
  // The polyhedral path of execute() (polyhedral_event.cpp): unloading, cut, release, items.
  // The parent's contacts given back virtually, less the fracture work m E_min(d) (docs/MODEL.md §6),
  // booked in the tallies: the same for sphere and polyhedral parents.
  ContactUnloading unloadParent(BreakageHost& host, std::size_t i, double mass_kg, double d_m, double& virtual_damping,
                                double crack_area_m2 = 0.0);
  void preparePolyhedral(BreakageHost& host, const BreakageStepData& step, std::size_t i, double probability,
                         const BreakageColumns& col, std::vector<Replacement>& reps, std::vector<Pending>& pend,
                         double& virtual_damping);

  BreakageParams p_;
  std::mt19937_64* rng_;
  bool has_ground_;
  double ground_z_;
  Gravity gravity_;
  double d_min_ = 0.0;
  EventTotals t_;
};

}  // namespace rocksweep::engine::breakage
