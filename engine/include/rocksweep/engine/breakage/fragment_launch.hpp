#pragma once
// How fragments leave an impact (issue 29; docs/MODEL.md §6 "Launch"): each fragment's launch
// velocity, whether it came from the first impact, the running maximum of the fragments' speeds,
// and the energy split at the moment the last fragment left. Kept in the hook's particle columns
// so that it follows the particles through every replacement; written as the result's per-fragment
// launch keys and its `launch` block (schemas/result.schema.json).
#include <cstddef>
#include <functional>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <rocksweep/engine/breakage/breakage_event.hpp>
#include <rocksweep/engine/breakage_hook.hpp>

namespace rocksweep::engine::breakage {

// One final fragment as the statistics see it.
struct LaunchedFragment {
  double mass_kg = 0.0;
  Eigen::Vector3d velocity_m_s{0, 0, 0};  // the launch velocity
  double kinetic_J = 0.0;                 // translational + rotational at launch
  bool free = false;                      // left free (else: its last state)
  bool first_impact = false;
};

// The launch direction of a velocity against the ground normal n and the incoming horizontal
// direction h (unit, perpendicular to n): the angle from n in [0, 180] degrees and the azimuth of
// its horizontal part from h in (-180, 180], counter-clockwise about n. Both NaN for v = 0, the
// azimuth NaN for a velocity along n.
struct LaunchDirection {
  double angle_from_normal_deg = 0.0;
  double azimuth_deg = 0.0;
};
LaunchDirection launchDirection(const Eigen::Vector3d& v, const Eigen::Vector3d& normal, const Eigen::Vector3d& horizontal);

// The smallest value at which the cumulative weight of the values sorted ascending reaches q of
// the total (the weighted quantile as a step, no interpolation; d50's "median piece" rule).
double weightedQuantile(std::vector<std::pair<double, double>> value_weight, double q);

// The `launch.first_impact` / `launch.all` statistics of a set of fragments (schema: result
// `launch`). impact_speed_m_s 0 leaves the speed ratios null.
nlohmann::json launchStatistics(const std::vector<LaunchedFragment>& fragments, double block_mass_kg, double impact_speed_m_s,
                                const Eigen::Vector3d& normal, const Eigen::Vector3d& horizontal);

// Principal dimensions a >= b >= c of the box with the same mass and principal moments of inertia
// (a^2 = 6 (I_b + I_c - I_a) / m with I_a <= I_b <= I_c, the moment about a's axis the smallest).
Eigen::Vector3d equivalentBoxDimensions_m(const Eigen::Vector3d& principal_moments_kg_m2, double mass_kg);

class FragmentLaunch {
 public:
  // Registers the columns (after the hook's own) and appends the inherited one to col.inherited;
  // the impact velocity is the block material's centre-of-mass velocity now (t = 0: a rockfall
  // block starts touching the ground at its impact velocity).
  void initialize(BreakageHost& host, BreakageColumns& col);
  // After every step: fragments that touch nothing now are launched; initial particles that left
  // their first contact episode stop passing first impact on; the running maximum speed.
  // `may_break(i)`: whether initial particle i could still break (else its episode is not watched).
  void track(BreakageHost& host, double time_s, const EventTotals& totals, const std::function<bool(std::size_t)>& may_break);

  // Per-fragment keys added to one `fragments[]` entry for particle i.
  void addFragmentKeys(nlohmann::json& entry, const BreakageHost& host, std::size_t i) const;
  // The fragment as the statistics see it (its last state if never free).
  LaunchedFragment fragment(const BreakageHost& host, std::size_t i) const;
  // The `launch` block for the final fragments at `indices`.
  nlohmann::json block(const BreakageHost& host, const std::vector<std::size_t>& indices, const EventTotals& totals) const;

 private:
  // State of a particle (column `launch_state`): initial particles before, in and after their
  // first contact episode; fragments before and after their launch (new particles: pending).
  static constexpr double kInitialUntouched = 0.0, kInitialTouching = 1.0, kInitialLeft = 2.0, kPending = 3.0, kLaunched = 4.0;
  struct Snapshot {
    bool taken = false;
    double time_s = 0.0, stored_J = 0.0, items_J = 0.0, fracture_J = 0.0;
  };
  Snapshot snapshotNow(const BreakageHost& host, double time_s, const EventTotals& totals) const;
  nlohmann::json energySplit(const std::vector<LaunchedFragment>& set, const Snapshot& at) const;

  std::size_t state_ = 0, lineage_ = 0, first_ = 0, vx_ = 0, vy_ = 0, vz_ = 0, time_ = 0, kinetic_ = 0;
  Eigen::Vector3d normal_{0, 0, 1}, horizontal_{1, 0, 0}, impact_velocity_{0, 0, 0};
  double impact_speed_ = 0.0, block_mass_ = 0.0, initial_stored_J_ = 0.0, initial_kinetic_J_ = 0.0;
  double max_speed2_ = 0.0, max_speed_time_ = 0.0;  // the running maximum of |v|^2 over fragments
  bool watching_ = true;                            // some particle may still change its launch state
  std::uint64_t seen_next_id_ = 0;
  std::vector<std::uint8_t> watched_;  // per step: 0 not watched, 1 watched, 2 watched and on the ground
  Snapshot first_end_;                 // at the last step in which a first-impact fragment was launched
};

}  // namespace rocksweep::engine::breakage
