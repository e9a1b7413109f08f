#pragma once
#include <string>
#include <vector>

#include <rocksweep/engine/scene_defaults.hpp>

namespace rocksweep::engine {

// One material as the engine uses it. youngs_modulus_Pa already includes numerics.stiffness_scale.
// Defaults: the scene schema's (scene_defaults.hpp).
struct Material {
  std::string name;
  double youngs_modulus_Pa = 0.0;                                         // > 0 (scaled)
  double unscaled_youngs_modulus_Pa = 0.0;                                // as given in the scene
  double poisson_ratio = 0.25;                                            // [0, 0.49]
  double density_kg_m3 = 0.0;                                             // > 0
  double friction = materialDefault<double>("friction");                  // Coulomb coefficient, >= 0
  double restitution = materialDefault<double>("restitution");            // (0, 1]
  double rolling_friction = materialDefault<double>("rolling_friction");  // >= 0; 0 = no rolling resistance
  // A rigid tool for breakage energy (the drop-weight test's ball): a body of this material takes
  // no share of a contact's loading work; its partner takes all of it.
  bool rigid_tool = materialDefault<bool>("rigid_tool");

  double shearModulus_Pa() const { return youngs_modulus_Pa / (2.0 * (1.0 + poisson_ratio)); }
  // Normal compliance (1 - nu^2) / E, 1/Pa: the share of a contact's loading work a particle takes.
  double compliance_1_Pa() const { return (1.0 - poisson_ratio * poisson_ratio) / youngs_modulus_Pa; }
};

// Contact coefficients of one material pair, derived once (Hertz-Mindlin; docs/MODEL.md, contact law).
struct PairCoefficients {
  double e_star_Pa = 0.0;                 // 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2
  double g_star_Pa = 0.0;                 // 1/G* = 2(2-nu1)(1+nu1)/E1 + 2(2-nu2)(1+nu2)/E2
  double damping_factor = 0.0;            // -2 sqrt(5/6) beta, beta = ln e / sqrt(ln^2 e + pi^2); >= 0
  double tangential_damping_ratio = 0.0;  // c_t / c_n = sqrt(S_t / S_n) = sqrt(4 G* / E*)
  double friction = 0.0;
  double rolling_friction = 0.0;
  double restitution = 0.0;
  double load_share_first = 0.5;  // loading-work share of the first material's particle (compliance, or 0/1 with a rigid tool)
};

// Builds the coefficients for materials a and b with the given restitution/friction.
PairCoefficients makePairCoefficients(const Material& a, const Material& b, double restitution, double friction,
                                      double rolling_friction);

// A dense n x n table of pair coefficients (symmetric except load_share_first).
struct PairTable {
  int n = 0;
  std::vector<PairCoefficients> table;
  const PairCoefficients& at(int a, int b) const { return table[static_cast<std::size_t>(a * n + b)]; }
  PairCoefficients& at(int a, int b) { return table[static_cast<std::size_t>(a * n + b)]; }
};

}  // namespace rocksweep::engine
