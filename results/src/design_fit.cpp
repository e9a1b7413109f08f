#include <rocksweep/results/design_fit.hpp>

#include <Eigen/Dense>
#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

namespace rocksweep::results {
namespace {

constexpr const char* kForm = "B_r = 1 - exp(-(x (d_i / 1 m)^beta / x0)^k)";

// Parameters in the order ln x0, k, beta: x0 is fitted on its log, so that its interval (from the
// log's) stays positive where the data lie far below saturation and x0 is poorly determined.
using Params = Eigen::Vector3d;
constexpr double kMaxAbsLnX0 = 50.0, kMaxAbsBeta = 20.0;  // the search box

struct Model {
  double f;
  Eigen::Vector3d grad;  // df/d(ln x0, k, beta)
};
Model model(double x, double d_m, const Params& p) {
  const double ld = std::log(d_m / DesignFit::kSizeRef_m);
  const double lq = std::log(x) - p(0) + p(2) * ld;  // ln q, q = x (d/1 m)^beta / x0
  const double u = std::exp(p(1) * lq);
  const double e = std::exp(-u);
  return {1.0 - e, Eigen::Vector3d(-e * p(1) * u, e * u * lq, e * p(1) * u * ld)};
}

double chi2Of(const std::vector<DesignPoint>& pts, const Params& p) {
  double c = 0;
  for (const auto& q : pts) {
    const double r = (q.y - model(q.x, q.block_diameter_m, p).f) / q.standard_error;
    c += r * r;
  }
  return c;
}

double tQuantile95(std::size_t dof) {
  return boost::math::quantile(boost::math::students_t(static_cast<double>(std::max<std::size_t>(dof, 1))), 0.975);
}

// J^T W J over the first np parameters.
Eigen::MatrixXd normalMatrix(const std::vector<DesignPoint>& pts, const Params& p, int np, Eigen::VectorXd* g) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(np, np);
  if (g) *g = Eigen::VectorXd::Zero(np);
  for (const auto& q : pts) {
    const Model m = model(q.x, q.block_diameter_m, p);
    const Eigen::VectorXd j = m.grad.head(np);
    const double w = 1.0 / (q.standard_error * q.standard_error);
    a += w * j * j.transpose();
    if (g) *g += w * (q.y - m.f) * j;
  }
  return a;
}

Params paramsOf(const DesignFit& f) { return Params(std::log(f.x0), f.k, f.beta); }

}  // namespace

double DesignFit::value(double x, double block_diameter_m) const { return model(x, block_diameter_m, paramsOf(*this)).f; }

Interval DesignFit::band(double x, double block_diameter_m) const {
  const Model m = model(x, block_diameter_m, paramsOf(*this));
  const auto np = static_cast<Eigen::Index>(n_params);
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> c(covariance.data(), np, np);
  const Eigen::VectorXd j = m.grad.head(np);
  const double h = t95 * std::sqrt(std::max(0.0, j.dot(c * j)));
  return {m.f - h, m.f + h};
}

nlohmann::json DesignFit::toJson() const {
  nlohmann::json pts = nlohmann::json::array();
  std::map<double, std::pair<double, int>> by_size;  // mean residual in sigma per block size
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    pts.push_back({{"x", p.x},
                   {"br", p.y},
                   {"standard_error", p.standard_error},
                   {"replicates", p.replicates},
                   {"block_diameter_m", p.block_diameter_m},
                   {"fit", value(p.x, p.block_diameter_m)},
                   {"residual", residuals[i]}});
    auto& s = by_size[p.block_diameter_m];
    s.first += residuals[i] / p.standard_error;
    ++s.second;
  }
  nlohmann::json sizes = nlohmann::json::array();
  for (const auto& [d, s] : by_size)
    sizes.push_back({{"block_diameter_m", d}, {"mean_residual_in_sigma", s.first / s.second}, {"points", s.second}});
  nlohmann::json cov = nlohmann::json::array();
  for (std::size_t r = 0; r < n_params; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (std::size_t c = 0; c < n_params; ++c) row.push_back(covariance[r * n_params + c]);
    cov.push_back(row);
  }
  nlohmann::json j = {{"variable", variable},
                      {"form", kForm},
                      {"x0", x0},
                      {"x0_95", {x0_95.low, x0_95.high}},
                      {"k", k},
                      {"k_95", {k_95.low, k_95.high}},
                      {"beta", beta},
                      {"block_size_term", block_size_term},
                      {"block_size_reference_m", kSizeRef_m},
                      {"parameters", block_size_term ? nlohmann::json{"ln_x0", "k", "beta"} : nlohmann::json{"ln_x0", "k"}},
                      {"covariance", cov},
                      {"chi2", chi2},
                      {"dof", dof},
                      {"reduced_chi2", reduced_chi2},
                      {"validity_range", {x_min, x_max}},
                      {"block_size_range_m", {d_min_m, d_max_m}},
                      {"method",
                       "weighted least squares (Levenberg-Marquardt), weights 1/SE^2 of the replicate means (floored at "
                       "their median); covariance scaled by the reduced chi^2 when > 1; 95 % intervals with Student's t, "
                       "n - p dof; beta fitted only with two or more block sizes (else 0)"},
                      {"residual_by_block_size", sizes},
                      {"points", pts}};
  if (block_size_term) j["beta_95"] = {beta_95.low, beta_95.high};
  return j;
}

std::vector<DesignPoint> designPoints(const std::vector<GroupSummary>& groups, bool froude) {
  std::vector<DesignPoint> out;
  for (const auto& g : groups) {
    const double n = static_cast<double>(g.members.size());
    out.push_back({froude ? g.froude : g.characteristic_length.mean, g.relative_breakage.mean,
                   n >= 2 ? g.relative_breakage.stddev / std::sqrt(n) : 0.0, g.members.size(), g.block_diameter_m});
  }
  return out;
}

DesignFit fitDesignEquation(const std::vector<DesignPoint>& input, const std::string& variable) {
  std::set<double> sizes;
  for (const auto& p : input) {
    if (!(p.x > 0) || !std::isfinite(p.y)) throw std::invalid_argument("a point has x <= 0 or a non-finite B_r");
    if (!(p.block_diameter_m > 0)) throw std::invalid_argument("a point has a block size <= 0");
    sizes.insert(p.block_diameter_m);
  }
  const bool size_term = sizes.size() >= 2;
  const int np = size_term ? 3 : 2;
  if (input.size() < static_cast<std::size_t>(np) + 1)
    throw std::invalid_argument("needs at least " + std::to_string(np + 1) + " points for " + std::to_string(np) +
                                " parameters, has " + std::to_string(input.size()));
  std::vector<DesignPoint> pts = input;
  std::vector<double> positive;
  for (const auto& p : pts)
    if (p.standard_error > 0) positive.push_back(p.standard_error);
  double floor = 0.01;  // no spread anywhere: equal weights
  if (!positive.empty()) {
    std::nth_element(positive.begin(), positive.begin() + static_cast<long>(positive.size() / 2), positive.end());
    floor = positive[positive.size() / 2];
  }
  // A few replicates estimate a standard error poorly; one that came out small by chance would
  // pull the curve to its point, so no point weighs more than one at the median error.
  for (auto& p : pts) p.standard_error = std::max(p.standard_error, floor);

  // Start: the linear fit of ln(-ln(1 - y)) = k ln x - k ln x0 over points with 0 < y < 1, beta = 0.
  Params p(0.0, 1.0, 0.0);  // ln x0, k, beta
  {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (const auto& q : pts)
      if (q.y > 0.01 && q.y < 0.99) {
        const double lx = std::log(q.x), ly = std::log(-std::log(1 - q.y));
        sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly, ++n;
      }
    if (n >= 2 && sxx * n - sx * sx > 0) {
      p(1) = (n * sxy - sx * sy) / (n * sxx - sx * sx);
      const double b = (sy - p(1) * sx) / n;
      if (p(1) > 0) p(0) = -b / p(1);
    }
    if (!(p(1) > 0) || !std::isfinite(p(0))) {
      std::vector<double> xs;
      for (const auto& q : pts) xs.push_back(q.x);
      std::sort(xs.begin(), xs.end());
      p(0) = std::log(xs[xs.size() / 2]), p(1) = 1;
    }
  }
  double chi2 = chi2Of(pts, p), lambda = 1e-3;
  for (int it = 0; it < 1000; ++it) {
    Eigen::VectorXd g;
    Eigen::MatrixXd damped = normalMatrix(pts, p, np, &g);
    damped.diagonal() *= 1 + lambda;
    const Eigen::VectorXd step = damped.ldlt().solve(g);
    Params trial = p;
    trial.head(np) += step;
    const double nchi2 =
        (std::abs(trial(0)) < kMaxAbsLnX0 && trial(1) > 0 && std::abs(trial(2)) < kMaxAbsBeta) ? chi2Of(pts, trial) : INFINITY;
    if (nchi2 <= chi2) {
      bool done = chi2 - nchi2 <= 1e-12 * (1 + chi2);
      for (int i = 0; i < np; ++i) done = done && std::abs(step(i)) <= 1e-10 * std::max(1.0, std::abs(p(i)));
      p = trial, chi2 = nchi2, lambda = std::max(lambda / 10, 1e-12);
      if (done) break;
    } else {
      lambda *= 10;
      if (lambda > 1e12) break;  // no step lowers chi^2: at the minimum to rounding
    }
  }
  // A minimum on the edge of the search box is none: the data do not hold the form's parameters
  // (e.g. x0 -> infinity with k -> 0 where B_r shows no trend along x).
  if (std::abs(p(0)) > 0.99 * kMaxAbsLnX0 || std::abs(p(2)) > 0.99 * kMaxAbsBeta)
    throw std::invalid_argument("no fit: the least-squares minimum runs to the edge (x0 = " + std::to_string(std::exp(p(0))) +
                                ", k = " + std::to_string(p(1)) + ", beta = " + std::to_string(p(2)) +
                                "): these points do not determine the form's parameters");
  const Eigen::MatrixXd a = normalMatrix(pts, p, np, nullptr);
  Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
  if (!lu.isInvertible() || std::abs(a.determinant()) < 1e-300)
    throw std::invalid_argument("the fit is degenerate (its parameters cannot all be determined)");
  DesignFit fit;
  fit.variable = variable;
  fit.x0 = std::exp(p(0)), fit.k = p(1), fit.beta = p(2), fit.chi2 = chi2;
  fit.block_size_term = size_term;
  fit.n_params = static_cast<std::size_t>(np);
  fit.n_points = pts.size(), fit.dof = pts.size() - fit.n_params;
  fit.reduced_chi2 = fit.dof ? chi2 / static_cast<double>(fit.dof) : 0.0;
  const Eigen::MatrixXd cov = lu.inverse() * std::max(1.0, fit.reduced_chi2);
  for (int r = 0; r < np; ++r)
    for (int c = 0; c < np; ++c) fit.covariance.push_back(cov(r, c));
  fit.t95 = tQuantile95(fit.dof);
  auto interval = [&](int i) { return Interval{p(i) - fit.t95 * std::sqrt(cov(i, i)), p(i) + fit.t95 * std::sqrt(cov(i, i))}; };
  const Interval ln_x0 = interval(0);
  fit.x0_95 = {std::exp(ln_x0.low), std::exp(ln_x0.high)}, fit.k_95 = interval(1);
  if (size_term) fit.beta_95 = interval(2);
  fit.x_min = fit.x_max = pts.front().x;
  fit.d_min_m = *sizes.begin(), fit.d_max_m = *sizes.rbegin();
  for (const auto& q : pts) {
    fit.x_min = std::min(fit.x_min, q.x), fit.x_max = std::max(fit.x_max, q.x);
    fit.residuals.push_back(q.y - model(q.x, q.block_diameter_m, p).f);
  }
  fit.points = std::move(pts);
  return fit;
}

DesignFits fitDesignEquations(const std::vector<GroupSummary>& groups) {
  DesignFits out;
  for (const bool froude : {true, false}) {
    try {
      (froude ? out.froude : out.h_over_d50) = fitDesignEquation(designPoints(groups, froude), froude ? "froude" : "h_over_d50");
    } catch (const std::invalid_argument& e) {
      (froude ? out.froude_error : out.h_over_d50_error) = e.what();
    }
  }
  return out;
}

nlohmann::json DesignFits::toJson() const {
  nlohmann::json out = {{"form", kForm}};
  out["froude"] = froude ? froude->toJson() : nlohmann::json{{"error", froude_error}};
  out["h_over_d50"] = h_over_d50 ? h_over_d50->toJson() : nlohmann::json{{"error", h_over_d50_error}};
  return out;
}

nlohmann::json designFitsJson(const std::vector<GroupSummary>& groups) { return fitDesignEquations(groups).toJson(); }

std::optional<Interval> meanInterval(double value, double stddev, std::size_t n) {
  if (n < 2) return std::nullopt;
  const double h = tQuantile95(n - 1) * stddev / std::sqrt(static_cast<double>(n));
  return Interval{value - h, value + h};
}

}  // namespace rocksweep::results
