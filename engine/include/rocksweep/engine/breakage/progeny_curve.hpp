#pragma once
// Progeny size curve of one breakage event: mass fraction passing d / d_parent, built from t10 with
// the incomplete-beta t_n family (docs/MODEL.md §4; paper eq. 3 with the /100 restored).
#include <array>
#include <vector>

namespace rocksweep::engine::breakage {

// n of the t_n family, in the order of the tn_alpha / tn_beta arrays of the scene.
inline constexpr std::array<double, 5> kTnSizes{2.0, 4.0, 25.0, 50.0, 75.0};

// alpha_n, beta_n for n = 2, 4, 25, 50, 75 (defaults alpha_n = 1, beta_n = 9/(n-1), which give the
// closed form t_n = 1 - (1 - t10)^{9/(n-1)} of LIGGGHTS-PFM and t_10 = t10 exactly).
struct TnFamily {
  std::array<double, 5> alpha{1.0, 1.0, 1.0, 1.0, 1.0};
  std::array<double, 5> beta{9.0, 3.0, 9.0 / 24.0, 9.0 / 49.0, 9.0 / 74.0};
};

// t_n = 100 * I_{t10/100}(alpha, beta) [percent], boost::math::ibeta. t10 in [0, 100].
double tnPercent(double t10_pct, double alpha, double beta);

// Cumulative mass fraction passing, as a function of the size ratio x = d / d_parent in (0, 1].
// Knots (1, 1), (1/2, t2), (1/4, t4), (1/10, t10), (1/25, t25), (1/50, t50), (1/75, t75), joined
// linearly in ln x (monotone by construction; a user family whose t_n is not decreasing in n is
// made monotone by a running minimum). Below x = 1/75 the curve is the power law
// F = t75 (75 x)^m with m the log-log slope of the last segment, clamped to [0.5, 3] so that the
// fines tail always closes (F -> 0 as x -> 0) and stays a plausible Gaudin-Schumann exponent.
// Invariants: passing(1) = 1, non-decreasing in x, passing in [0, 1].
class ProgenyCurve {
 public:
  ProgenyCurve(double t10_pct, const TnFamily& family);

  double t10Percent() const noexcept { return t10_pct_; }
  double passing(double size_ratio) const;
  // m of the power-law tail F = t75 (75 x)^m below x = 1/75.
  double tailExponent() const noexcept { return tail_exponent_; }
  // Inverse of passing: the size ratio at which the curve reaches `fraction` (first rise).
  // f in [0, 1]; returns a ratio in (0, 1].
  double ratioAtPassing(double fraction) const;

 private:
  double t10_pct_;
  std::vector<double> ln_x_;     // knots, ascending ln(d/d_parent): ln(1/75) .. 0
  std::vector<double> passing_;  // fraction passing at the knots, non-decreasing
  double tail_exponent_;         // m of the power-law tail below 1/75
};

}  // namespace rocksweep::engine::breakage
