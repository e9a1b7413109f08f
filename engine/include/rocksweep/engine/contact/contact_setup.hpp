#pragma once
// What the contact kernels read besides the particles and the neighbour list (issue 27: kernels
// over explicit state, not Simulation members): the scene's law table and ground, one step's
// settings, and what one force evaluation books (committed to the ledger by the caller).
#include <cstddef>
#include <cstdint>

#include <rocksweep/engine/gravity.hpp>
#include <rocksweep/engine/material.hpp>

namespace rocksweep::engine {

// Fixed for a run.
struct ContactSetup {
  const PairTable* pairs = nullptr;  // (n_materials x n_materials), the ground's material included
  bool has_ground = false;
  double ground_z_m = 0.0;
  int ground_material = 0;
  bool ground_compliance_split = false;  // ground.loading_work_split "compliance": the ground takes its share
  Gravity gravity{0.0};
  double gravity_m_s2 = 0.0;  // magnitude
};

// One evaluation.
struct StepContext {
  double dt_s = 0.0;
  std::uint8_t* asleep = nullptr;  // sleeping flags, or null when sleeping is off
  // A sleeper wakes only for a touching body this fast (hysteresis: neighbours still settling at
  // about the sleep speed would otherwise keep waking it).
  double wake_speed_m_s = 0.0;
};

// What one evaluation found and dissipated (filled only by a committing evaluation). Kernels run
// one after another on one tally, in a fixed order, so the sums round the same every run.
struct ContactTally {
  double damping_J = 0.0, friction_J = 0.0;
  double integration_J = 0.0;                      // the sphere normal springs' time-integration error (contact_law.hpp)
  double max_overlap_fraction = 0.0;               // of the smaller size
  std::int64_t overlap_i = -1, overlap_j = -1;     // the worst pair (j = -1: the ground)
  std::size_t awake_contacts = 0;                  // contacts with an awake body (free flight needs 0)
  std::uint64_t ground_impacts = 0, wake_ups = 0;  // ground contacts begun; sleepers woken
};

// A kernel's running sums: continued from the tally and written back at its end, so that the
// kernels of one evaluation add in one sequence (and keep the sums in registers meanwhile).
struct RunningTally {
  double damp_J, fric_J, max_ov, integ_J;
  std::int64_t ov_i, ov_j;
  std::size_t awake_contacts;
  std::uint64_t ground_impacts, wake_ups;

  static RunningTally from(const ContactTally& t) {
    return {t.damping_J, t.friction_J,     t.max_overlap_fraction, t.integration_J, t.overlap_i,
            t.overlap_j, t.awake_contacts, t.ground_impacts,       t.wake_ups};
  }
  void writeTo(ContactTally& t) const {
    t.damping_J = damp_J, t.friction_J = fric_J, t.max_overlap_fraction = max_ov, t.integration_J = integ_J;
    t.overlap_i = ov_i, t.overlap_j = ov_j;
    t.awake_contacts = awake_contacts;
    t.ground_impacts = ground_impacts, t.wake_ups = wake_ups;
  }
};

}  // namespace rocksweep::engine
