#pragma once
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/results/interval.hpp>
#include <rocksweep/results/job_metrics.hpp>

namespace rocksweep::results {

// The design equation (paper §4: B_r as a saturating function of the Froude number, or of
// H_i/d50), with a block-size term: B_r = 1 - exp[-(x (d_i / 1 m)^beta / x0)^k]. At a given Fr
// the specific impact energy g H_i = Fr g d_i / 2 grows with d_i while the threshold E_min ~ 1/d_i
// falls (eq. 1), so B_r is no function of Fr alone; beta takes that up (the form without it left
// residuals ordered by block size, -3.0 sigma at 0.5 m to +2.6 sigma at 3 m, engine 0.8.0). beta is
// fitted only where the points hold two or more block sizes (else 0 and 2 parameters).
// Weighted least squares (Levenberg-Marquardt on chi^2 = sum ((y_i - f(x_i, d_i)) / sigma_i)^2)
// to the replicate means y_i with sigma_i the standard error of each mean (replicate standard
// deviation / sqrt(n)), floored at the median sigma of all points: a few replicates estimate sigma
// poorly, and a point whose sigma came out small by chance (or is 0: one replicate, no spread)
// would otherwise pull the curve to itself (without the floor the 95 % intervals covered the true
// values in 79 % of synthetic sets of 4 replicates, with it in 97 %; tests/results/test_design_fit.cpp).
// Covariance (J^T W J)^-1, scaled by the reduced chi^2 when that exceeds 1 (misfit counts as
// noise); 95 % intervals use Student's t with n - p degrees of freedom (Boost.Math); x0 is fitted on
// its log, and its interval is the exponential of the log's (always positive).
struct DesignPoint {
  double x = 0.0;               // Fr or H_i/d50 (point mean)
  double y = 0.0;               // mean B_r
  double standard_error = 0.0;  // of the mean (as weighted, after the floor above)
  std::size_t replicates = 0;
  double block_diameter_m = 0.0;
};

struct DesignFit {
  static constexpr double kSizeRef_m = 1.0;  // d_i of the block-size term's reference
  std::string variable;                      // "froude" or "h_over_d50"
  double x0 = 0.0, k = 0.0, beta = 0.0;
  Interval x0_95, k_95, beta_95;
  bool block_size_term = false;    // beta fitted (two or more block sizes)
  std::vector<double> covariance;  // n_params x n_params, row-major, order ln x0, k[, beta]
  std::size_t n_params = 2;
  double chi2 = 0.0;
  std::size_t n_points = 0, dof = 0;
  double reduced_chi2 = 0.0;
  double t95 = 0.0;                     // Student's t quantile 0.975 at dof
  double x_min = 0.0, x_max = 0.0;      // validity range: the fitted points' span
  double d_min_m = 0.0, d_max_m = 0.0;  // and their block sizes
  std::vector<DesignPoint> points;
  std::vector<double> residuals;  // y_i - f(x_i, d_i), in the order of points

  double value(double x, double block_diameter_m = kSizeRef_m) const;
  // 95 % confidence band of the fitted curve at (x, d_i) (delta method on the covariance).
  Interval band(double x, double block_diameter_m = kSizeRef_m) const;
  bool inRange(double x) const { return x >= x_min * (1 - 1e-9) && x <= x_max * (1 + 1e-9); }
  bool inSizeRange(double block_diameter_m) const {
    return block_diameter_m >= d_min_m * (1 - 1e-9) && block_diameter_m <= d_max_m * (1 + 1e-9);
  }
  nlohmann::json toJson() const;
};

// The points of Fig. 6a (froude = true: x = Fr) or 6b (x = H_i/d50), one per (d_i, H_i) group.
std::vector<DesignPoint> designPoints(const std::vector<GroupSummary>& groups, bool froude);

// Throws std::invalid_argument with the reason when the data cannot be fitted (fewer than 3
// points, x <= 0, no convergence).
DesignFit fitDesignEquation(const std::vector<DesignPoint>& points, const std::string& variable);

// Both fits of a store's groups (against Fr and against H_i/d50), each the fit or why there is none.
struct DesignFits {
  std::optional<DesignFit> froude, h_over_d50;
  std::string froude_error, h_over_d50_error;
  const std::optional<DesignFit>& of(bool froude_axis) const { return froude_axis ? froude : h_over_d50; }
  // For charts.json: {"form", "froude": fit or {"error"}, "h_over_d50": ...}.
  nlohmann::json toJson() const;
};
DesignFits fitDesignEquations(const std::vector<GroupSummary>& groups);
nlohmann::json designFitsJson(const std::vector<GroupSummary>& groups);  // fitDesignEquations(groups).toJson()

// The 95 % interval of an interpolated replicate mean: value +- t(n-1) * stddev / sqrt(n), n the
// fewest replicates among the supports; std::nullopt for n < 2.
std::optional<Interval> meanInterval(double value, double stddev, std::size_t n);

}  // namespace rocksweep::results
