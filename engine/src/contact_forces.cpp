// The step's force evaluation: the sphere kernels (contact/sphere_kernels.cpp), then the
// polyhedral contacts, and what they found committed to the ledger.
#include <rocksweep/engine/contact/sphere_kernels.hpp>
#include <rocksweep/engine/contact/virtual_unloading.hpp>
#include <rocksweep/engine/simulation.hpp>

#include <algorithm>
#include <cmath>

#include <rocksweep/engine/contact_law.hpp>

namespace rocksweep::engine {

void Simulation::computeForces(bool commit) {
  const bool rolling = config_.rolling_resistance;
  const bool breakage = breakage_active_;
  ContactTally tally;
  if (commit) {
    if (rolling) {
      breakage ? sphereForces<true, true, true>(tally) : sphereForces<true, false, true>(tally);
    } else {
      breakage ? sphereForces<false, true, true>(tally) : sphereForces<false, false, true>(tally);
    }
  } else {
    rolling ? sphereForces<true, false, false>(tally) : sphereForces<false, false, false>(tally);
  }
  if (commit) commitTally(tally, true);
  if (!shapes_) return;
  ContactTally shape_tally;
  const StepContext step = stepContext();
  if (!commit)
    poly_->forces<false, false>(store_, cols_, contact_setup_, step, shape_tally);
  else if (breakage)
    poly_->forces<true, true>(store_, cols_, contact_setup_, step, shape_tally);
  else
    poly_->forces<false, true>(store_, cols_, contact_setup_, step, shape_tally);
  if (commit) commitTally(shape_tally, false);
}

template <bool kRolling, bool kBreakage, bool kCommit>
void Simulation::sphereForces(ContactTally& tally) {
  const StepContext step = stepContext();
  startForces<kRolling, kBreakage, kCommit>(store_, cols_, contact_setup_);
  spherePairForces<kRolling, kBreakage, kCommit>(store_, nl_, cols_, contact_setup_, step, tally);
  if (contact_setup_.has_ground) sphereGroundForces<kRolling, kBreakage, kCommit>(store_, cols_, contact_setup_, step, tally);
}

StepContext Simulation::stepContext() {
  StepContext step;
  step.dt_s = dt_;
  step.asleep = sleep_speed_ > 0.0 ? store_.column(cols_.asleep).data() : nullptr;
  step.wake_speed_m_s = kWakeFactor * sleep_speed_;
  return step;
}

void Simulation::commitTally(const ContactTally& t, bool spheres) {
  damping_J_ += t.damping_J;
  friction_J_ += t.friction_J;
  max_overlap_fraction_seen_ = std::max(max_overlap_fraction_seen_, t.max_overlap_fraction);
  // The sphere kernels count first; the polyhedral contacts add theirs.
  awake_contacts_ = spheres ? t.awake_contacts : awake_contacts_ + t.awake_contacts;
  ground_impacts_ += t.ground_impacts;
  wake_ups_ += t.wake_ups;
  if (t.max_overlap_fraction > config_.numerics.max_overlap_fraction && !overlap_exceeded_) {
    overlap_exceeded_ = true;
    overlap_pair_ = {t.overlap_i, t.overlap_j};
  }
}

}  // namespace rocksweep::engine
