#pragma once
// The time step (docs/MODEL.md §2): the Rayleigh and Hertz bounds of the present particles, and
// the rule that turns them into the step.
#include <vector>

#include <rocksweep/engine/contact/contact_setup.hpp>
#include <rocksweep/engine/material.hpp>
#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine {

// Time-step bounds, s.
struct TimeStepBounds {
  double rayleigh_s = 0.0;  // min over particles of pi r sqrt(rho/G) / (0.1631 nu + 0.8766)
  double hertz_s = 0.0;     // 2.87 (m*^2 / (R* E*^2 v))^0.2 at the largest approach speed (inf at rest)
};

TimeStepBounds timeStepBounds(const ParticleStore& store, const std::vector<Material>& materials, const ContactSetup& setup);

// The next step: dt_fraction times the smaller bound. `full` (the particle set changed)
// recomputes it from scratch; otherwise only a speed more than 5 % above `speed_ref_m_s` (the
// speed of the last computation, updated here) can shrink it, never grow it. At rest or with no
// particles left the step stays `dt_s`.
double nextTimeStep_s(const ParticleStore& store, const std::vector<Material>& materials, const ContactSetup& setup,
                      double dt_fraction, bool full, double dt_s, double& speed_ref_m_s);

}  // namespace rocksweep::engine
