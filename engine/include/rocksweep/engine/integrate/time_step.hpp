#pragma once
// The time step (docs/MODEL.md §2): the Rayleigh and Hertz bounds of the present particles, and
// the rule that turns them into the step.
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <rocksweep/engine/contact/contact_setup.hpp>
#include <rocksweep/engine/material.hpp>
#include <rocksweep/engine/neighbor_list.hpp>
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

// The step of a scene with polyhedra (docs/POLYHEDRA.md §4): the same per-body bounds, but a
// body's Hertz bound takes the approach speeds it can meet, not twice the fastest body's: its own
// contact-point speed plus the fastest partner's in the neighbour list against another body (the
// list holds every pair that can touch before its next rebuild), its own speed against the ground,
// none against a body it has no pair with. Recomputed at every rebuild and particle change, up as
// well as down; between rebuilds, as soon as a pair or a body moves faster than the step allows
// (5 % slack: 1 % of t_c). A run with the legacy rule keeps one fragment's flight speed in every
// pile's step for the rest of the run; sphere-only scenes keep the legacy rule (nextTimeStep_s).
class LocalTimeStep {
 public:
  // Whether `dt_s` still holds: the list is the one of the last recompute and no body or pair
  // moves faster than it allows. Cheap (one pass over the bodies and the list's pairs).
  bool holds(const ParticleStore& store, const NeighborList& nl, double dt_s);
  // The step from the bounds (up or down); `full`: the particles changed. `contact_energy_J`: per
  // particle, the elastic energy of its contacts (each pair's to both bodies). Before the first
  // neighbour build the list holds no pairs: use nextTimeStep_s then.
  double recompute_s(const ParticleStore& store, const std::vector<Material>& materials, const ContactSetup& setup,
                     const NeighborList& nl, std::span<const double> contact_energy_J, double dt_fraction, bool full,
                     double dt_s);
  // The bounds at the present speeds and list (also the result's dt_rayleigh_s, dt_hertz_s).
  TimeStepBounds bounds(const ParticleStore& store, const std::vector<Material>& materials, const ContactSetup& setup,
                        const NeighborList& nl, std::span<const double> contact_energy_J) const;

 private:
  static constexpr double kGrowth = 1.02;                             // the step grows only by more than this factor
  static constexpr double kSpeedSlack = 1.05;                         // speed growth allowed before a recompute
  std::uint64_t builds_ = std::numeric_limits<std::uint64_t>::max();  // the list the allowances are for
  std::vector<double> speed_;                                         // per body, scratch
  std::vector<double> pair_allowed_, ground_allowed_;                 // per body: the largest approach speeds the step allows
};

}  // namespace rocksweep::engine
