#pragma once
#include <cmath>

namespace rocksweep::engine {

// Energy ledger of one run, J. Stored terms (kinetic, potential, elastic) are state functions
// evaluated on demand; dissipated terms are accumulated step by step:
//   damping_J   normal + tangential viscous damping work (velocity-Verlet midpoint velocities)
//   friction_J  tangential spring energy removed by the Coulomb cap (sliding) + rolling resistance
//   breakage_J  booked by the breakage hook (addBreakageEnergy)
//   integration_J  the time integration's own error in the sphere contacts' normal springs
//                  (contact_law.hpp normalSpringError_J; > 0: lost). It is numerical, not
//                  physical, so signedError() counts it as error: a run still fails when it
//                  exceeds the tolerance. unbookedError() is what no item explains.
// Potential energy is m g (z - z_ground) (z_ground = 0 without a ground).
struct EnergyLedger {
  double initial_J = 0.0;
  double kinetic_translational_J = 0.0;
  double kinetic_rotational_J = 0.0;
  double potential_J = 0.0;
  double elastic_J = 0.0;
  double damping_J = 0.0;
  double friction_J = 0.0;
  double breakage_J = 0.0;
  double integration_J = 0.0;

  double kinetic_J() const { return kinetic_translational_J + kinetic_rotational_J; }
  double stored_J() const { return kinetic_J() + potential_J + elastic_J; }
  double dissipated_J() const { return damping_J + friction_J + breakage_J; }
  // (E_now + E_dissipated - E_initial) / E_initial: > 0 means energy was created.
  double signedError() const {
    const double scale = initial_J > 0.0 ? initial_J : 1.0;
    return (stored_J() + dissipated_J() - initial_J) / scale;
  }
  double balanceError() const { return std::abs(signedError()); }
  // The same with the integration error booked: what no item explains (round-off when the books
  // are complete; polyhedral contacts do not book their integration error yet).
  double unbookedError() const {
    const double scale = initial_J > 0.0 ? initial_J : 1.0;
    return (stored_J() + dissipated_J() + integration_J - initial_J) / scale;
  }
};

}  // namespace rocksweep::engine
