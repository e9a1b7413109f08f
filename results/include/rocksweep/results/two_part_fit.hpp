#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/results/interval.hpp>

namespace rocksweep::results {

// The two-part design equation (issue 24, item 4): whether a block fragments at an impact, and how
// much it breaks when it does. E = g H_i is the specific impact energy (J/kg), d the block diameter,
// d_ref = 1 m.
//
//   P(d, E)        = 1 - exp[-a (d/d_ref)^b E]                       (Ab-T10-like incidence law)
//   B_r|frag(d, E) = B_inf [1 - exp(-E (d/d_ref)^c / E0)]            (saturating, with a plateau)
//   E[B_r](d, E)   = P(d, E) x B_r|frag(d, E)
//
// 1. Incidence: binomial maximum likelihood over the points (d_i, E_i, n_i replicates, k_i of them
//    fragmented), parameters ln a and b; b is fitted only where the points hold two or more block
//    sizes (else b = 0, one parameter). The linear predictor eta = ln a + b ln(d/d_ref) + ln E is
//    linear in the parameters and -log L is convex in eta (its second derivative per point is
//    (n-k) lambda + k r (lambda/(1-e^-lambda) - 1) >= 0, lambda = e^eta, r = lambda/(e^lambda - 1)),
//    so damped Newton on the observed information converges from any start when a maximum exists.
//    P, log P = log(-expm1(-lambda)) (log1p(-e^-lambda) for lambda > 1) and log(1-P) = -lambda are
//    evaluated so that k = 0 and k = n points give no NaN or inf. The covariance is the inverse
//    observed Fisher information at the maximum. 95 % intervals of ln a and b: PROFILE LIKELIHOOD
//    (the other parameter re-maximised; 2 [log L_max - log L_profile] = chi^2_1(0.95) = 3.8415),
//    an end left at +-infinity where the profile never drops that far inside the search box; the
//    Wald intervals (estimate +- 1.96 sd) are reported beside them. a's interval is exp of ln a's
//    (always positive). The band of P(d, E) is the Wald interval of eta (delta method,
//    x^T C x, x = (1, ln(d/d_ref)[, 0])) mapped through P = 1 - exp(-e^eta): it stays in [0, 1] by
//    construction. The log-likelihood includes the binomial coefficients ln C(n, k); the deviance
//    is 2 (log L_saturated - log L); residuals are the signed deviance and the Pearson residuals.
//    Refused (std::invalid_argument, the reason in words): fewer than 2 points; no replicate
//    fragmented anywhere, or every replicate fragmented everywhere (no information on a slope);
//    a maximum that runs to the edge of the search box (|ln a| or |b| near kMaxAbsLnA/kMaxAbsB:
//    outcomes separated, e.g. every small block intact and every large one fragmented); no
//    convergence.
// 2. B_r given fragmentation: weighted least squares (Levenberg-Marquardt) like design_fit.cpp, to
//    the mean B_r of the fragmented replicates at each point with >= 1 fragmented replicate;
//    parameters ln B_inf, ln E0 and (two or more block sizes) c. sigma_i is the standard error of
//    the mean, floored at the median of the positive standard errors; a point with ONE fragmented
//    replicate (no standard error) or with identical replicates (0) gets the floor. Where no point
//    has a positive standard error, all weights are 1 and the covariance is always scaled by the
//    reduced chi^2 (the scatter is the only measure of noise); otherwise it is scaled when the
//    reduced chi^2 exceeds 1. 95 % intervals: Student's t with n - p dof, B_inf's and E0's the exp
//    of their logs'. Refused: a minimum within 1e-3 of an edge of the search box (ln B_inf, ln E0,
//    c; e.g. B_inf and E0 running off together where B_r is proportional to E), and a plateau
//    B_inf > 1 (B_r cannot exceed 1): such data do not determine a plateau.
//    PLATEAU RULE: the fit is kept but flagged plateau_beyond_data = true (with plateau_note in
//    words) when B_inf's estimate exceeds the highest upper 95 % bound among the points,
//    max_i (y_i + t95 sigma_i) (sigma_i as weighted): the curve is still rising at the end of the
//    data and B_inf is an extrapolation, to be shown as "no plateau within the data", never as the
//    breakage a block reaches. The band of B_r|frag is the delta method on logit(B) (Student's t),
//    mapped back: inside (0, 1).
// 3. Expected B_r: value P x B. 95 % interval by a deterministic parametric bootstrap: kBootstrapDraws
//    parameter sets drawn once (std::mt19937_64 seeded with kBootstrapSeed, normal deviates by
//    Box-Muller from the raw 64-bit output, so the same inputs give bit-identical output on every
//    platform), the incidence parameters from N(estimate, covariance), the B|frag parameters from a
//    multivariate Student t with the fit's dof (normal / sqrt(chi^2_dof / dof), chi^2 as a sum of
//    squared normals); each draw's B|frag is capped at 1, so every draw of P x B lies in [0, 1]; the
//    interval is the 2.5 % and 97.5 % quantiles (linear interpolation between order statistics) of the
//    draws evaluated at (d, E). The same draws serve every (d, E), so the band is smooth.
struct IncidencePoint {
  double block_diameter_m = 0.0;
  double specific_energy_j_per_kg = 0.0;  // E = g H_i
  std::size_t replicates = 0;             // n
  std::size_t fragmented = 0;             // k <= n
};

struct FragmentedBreakagePoint {
  double block_diameter_m = 0.0;
  double specific_energy_j_per_kg = 0.0;
  double mean_br = 0.0;         // over the fragmented replicates
  double standard_error = 0.0;  // of that mean (stddev / sqrt(count)); 0 when count == 1
  std::size_t fragmented = 0;   // count of fragmented replicates (>= 1)
};

inline constexpr double kStandardGravity = 9.81;  // m/s^2, E = g H unless told otherwise
inline double specificImpactEnergy(double drop_height_m, double g = kStandardGravity) { return g * drop_height_m; }

struct IncidenceFit {
  static constexpr double kSizeRef_m = 1.0;
  static constexpr double kMaxAbsLnA = 60.0, kMaxAbsB = 30.0;  // the search box
  double a = 0.0, ln_a = 0.0, b = 0.0;
  Interval a_95, ln_a_95, b_95;         // profile likelihood (b_95 only with the size term)
  Interval ln_a_wald95, b_wald95;       // estimate +- 1.96 sd, for comparison
  bool block_size_term = false;         // b fitted (two or more block sizes)
  std::size_t n_params = 1;             // 1 (ln a) or 2 (ln a, b)
  std::vector<double> covariance;       // n_params x n_params, row-major, order ln a[, b]
  double log_likelihood = 0.0;          // with the ln C(n, k) terms
  double deviance = 0.0;                // 2 (log L_saturated - log L)
  std::size_t n_points = 0, dof = 0;    // dof = n_points - n_params
  double e_min = 0.0, e_max = 0.0;      // validity range: the fitted points' E (J/kg)
  double d_min_m = 0.0, d_max_m = 0.0;  // and block sizes
  std::vector<IncidencePoint> points;
  std::vector<double> deviance_residuals;  // sign(k - n P) sqrt(d_i), in the order of points
  std::vector<double> pearson_residuals;   // (k - n P) / sqrt(n P (1 - P))

  double linearPredictor(double block_diameter_m, double e) const;  // eta = ln a + b ln(d/d_ref) + ln E
  double probability(double block_diameter_m, double e) const;
  Interval band(double block_diameter_m, double e) const;  // 95 %, inside [0, 1]
  bool inRange(double block_diameter_m, double e) const;
  nlohmann::json toJson() const;
};

struct FragmentedBreakageFit {
  static constexpr double kSizeRef_m = 1.0;
  static constexpr double kMinLnBInf = -20.0, kMaxLnBInf = 5.0;  // the search box (B_inf > 1 refused)
  static constexpr double kMinLnE0 = -20.0, kMaxLnE0 = 30.0, kMaxAbsC = 20.0;
  double b_inf = 0.0, e0 = 0.0, c = 0.0;
  Interval b_inf_95, e0_95, c_95;  // Student's t (c_95 only with the size term)
  bool block_size_term = false;
  std::size_t n_params = 2;        // ln B_inf, ln E0[, c]
  std::vector<double> covariance;  // n_params x n_params, row-major, as scaled
  double chi2 = 0.0, reduced_chi2 = 0.0, t95 = 0.0, sigma_floor = 0.0;
  bool covariance_from_scatter = false;  // no point had a standard error
  std::size_t n_points = 0, dof = 0;
  double e_min = 0.0, e_max = 0.0, d_min_m = 0.0, d_max_m = 0.0;
  double data_upper_bound = 0.0;                // max_i (y_i + t95 sigma_i)
  bool plateau_beyond_data = false;             // b_inf > data_upper_bound (see the header comment)
  std::string plateau_note;                     // the rule's verdict in words
  std::vector<FragmentedBreakagePoint> points;  // standard_error as weighted (after the floor)
  std::vector<double> residuals;                // y_i - B(d_i, E_i)
  std::vector<double> normalized_residuals;     // residual / sigma_i

  double value(double block_diameter_m, double e) const;
  Interval band(double block_diameter_m, double e) const;  // 95 %, inside (0, 1)
  bool inRange(double block_diameter_m, double e) const;
  nlohmann::json toJson() const;
};

struct TwoPartFit {
  static constexpr std::size_t kBootstrapDraws = 2000;
  static constexpr std::uint64_t kBootstrapSeed = 0x7770A27F17ULL;
  IncidenceFit incidence;
  FragmentedBreakageFit breakage;
  double gravity = kStandardGravity;  // for formulaText's g H
  // Bootstrap draws, row-major kBootstrapDraws x (incidence.n_params + breakage.n_params).
  std::vector<double> draws;

  double probability(double block_diameter_m, double e) const { return incidence.probability(block_diameter_m, e); }
  double breakageGivenFragmentation(double block_diameter_m, double e) const { return breakage.value(block_diameter_m, e); }
  double value(double block_diameter_m, double e) const;       // E[B_r] = P x B_r|frag
  Interval interval(double block_diameter_m, double e) const;  // 95 %, inside [0, 1]
  // Both parts' validity ranges (the B|frag points are a subset of the incidence points in use).
  bool inRange(double block_diameter_m, double e) const {
    return incidence.inRange(block_diameter_m, e) && breakage.inRange(block_diameter_m, e);
  }
  // "P = 1 - exp(-a (d_i/1 m)^b g H), a = ... 1/(J/kg), b = ...; B_r|frag = B_inf [1 - exp(-(g H
  // (d_i/1 m)^c / E0))], B_inf = ..., E0 = ... J/kg, c = ...; E[B_r] = P x B_r|frag, g = 9.81 m/s^2",
  // every coefficient at %.6g (b = 0 / c = 0 printed where there is no size term).
  std::string formulaText() const;
  nlohmann::json toJson() const;  // {"form", "incidence", "breakage_given_fragmentation", "expected", ...}
};

// Each throws std::invalid_argument with the reason in words when the data cannot be fitted.
IncidenceFit fitIncidence(const std::vector<IncidencePoint>& points);
FragmentedBreakageFit fitFragmentedBreakage(const std::vector<FragmentedBreakagePoint>& points);
// Combines two fits (draws the bootstrap parameter sets).
TwoPartFit combineTwoPart(IncidenceFit incidence, FragmentedBreakageFit breakage, double gravity = kStandardGravity);
// Both fits; a failure names its part ("incidence: ..." / "B_r given fragmentation: ...").
TwoPartFit fitTwoPart(const std::vector<IncidencePoint>& incidence, const std::vector<FragmentedBreakagePoint>& breakage,
                      double gravity = kStandardGravity);

}  // namespace rocksweep::results
