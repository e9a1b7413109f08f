#include <rocksweep/engine/material.hpp>

#include <cmath>
#include <numbers>

namespace rocksweep::engine {

PairCoefficients makePairCoefficients(const Material& a, const Material& b, double restitution, double friction,
                                      double rolling_friction) {
  PairCoefficients c;
  const double ca = a.compliance_1_Pa();
  const double cb = b.compliance_1_Pa();
  c.e_star_Pa = 1.0 / (ca + cb);
  const double ga = 2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus_Pa;
  const double gb = 2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus_Pa;
  c.g_star_Pa = 1.0 / (ga + gb);
  // Tsuji / Antypov-Elliott calibration in the LIGGGHTS form: restitution independent of speed.
  const double ln_e = std::log(restitution);
  const double beta = ln_e / std::sqrt(ln_e * ln_e + std::numbers::pi * std::numbers::pi);
  c.damping_factor = -2.0 * std::sqrt(5.0 / 6.0) * beta;
  c.tangential_damping_ratio = std::sqrt(4.0 * c.g_star_Pa / c.e_star_Pa);
  c.friction = friction;
  c.rolling_friction = rolling_friction;
  c.restitution = restitution;
  // Loading work is strain energy: each body takes its compliance share, a rigid tool none.
  c.load_share_first = a.rigid_tool == b.rigid_tool ? ca / (ca + cb) : (a.rigid_tool ? 0.0 : 1.0);
  return c;
}

}  // namespace rocksweep::engine
