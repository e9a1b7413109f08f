#include <rocksweep/results/design_fit.hpp>

#include <Eigen/Dense>
#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace rocksweep::results {
namespace {

constexpr const char* kForm = "B_r = 1 - exp(-(x / x0)^k)";

struct Model {
  double f, d_x0, d_k;  // value and partial derivatives
};
Model model(double x, double x0, double k) {
  const double u = std::pow(x / x0, k);
  const double e = std::exp(-u);
  return {1.0 - e, -e * k * u / x0, e * u * std::log(x / x0)};
}

double chi2Of(const std::vector<DesignPoint>& pts, double x0, double k) {
  double c = 0;
  for (const auto& p : pts) {
    const double r = (p.y - model(p.x, x0, k).f) / p.standard_error;
    c += r * r;
  }
  return c;
}

double tQuantile95(std::size_t dof) {
  return boost::math::quantile(boost::math::students_t(static_cast<double>(std::max<std::size_t>(dof, 1))), 0.975);
}

}  // namespace

double DesignFit::value(double x) const { return model(x, x0, k).f; }

Interval DesignFit::band(double x) const {
  const Model m = model(x, x0, k);
  const double var = m.d_x0 * m.d_x0 * cov_x0x0 + 2 * m.d_x0 * m.d_k * cov_x0k + m.d_k * m.d_k * cov_kk;
  const double h = t95 * std::sqrt(std::max(0.0, var));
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
                   {"fit", value(p.x)},
                   {"residual", residuals[i]}});
    auto& s = by_size[p.block_diameter_m];
    s.first += residuals[i] / p.standard_error;
    ++s.second;
  }
  nlohmann::json sizes = nlohmann::json::array();
  for (const auto& [d, s] : by_size)
    sizes.push_back({{"block_diameter_m", d}, {"mean_residual_in_sigma", s.first / s.second}, {"points", s.second}});
  return {{"variable", variable},
          {"form", kForm},
          {"x0", x0},
          {"x0_95", {x0_95.low, x0_95.high}},
          {"k", k},
          {"k_95", {k_95.low, k_95.high}},
          {"covariance", {{cov_x0x0, cov_x0k}, {cov_x0k, cov_kk}}},
          {"chi2", chi2},
          {"dof", dof},
          {"reduced_chi2", reduced_chi2},
          {"validity_range", {x_min, x_max}},
          {"method",
           "weighted least squares (Levenberg-Marquardt), weights 1/SE^2 of the replicate means; covariance scaled by the "
           "reduced chi^2 when > 1; 95 % intervals with Student's t, n - 2 dof"},
          {"residual_by_block_size", sizes},
          {"points", pts}};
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
  if (input.size() < 3) throw std::invalid_argument("needs at least 3 points, has " + std::to_string(input.size()));
  std::vector<DesignPoint> pts = input;
  std::vector<double> positive;
  for (const auto& p : pts) {
    if (!(p.x > 0) || !std::isfinite(p.y)) throw std::invalid_argument("a point has x <= 0 or a non-finite B_r");
    if (p.standard_error > 0) positive.push_back(p.standard_error);
  }
  double floor = 0.01;  // no spread anywhere: equal weights
  if (!positive.empty()) {
    std::nth_element(positive.begin(), positive.begin() + static_cast<long>(positive.size() / 2), positive.end());
    floor = positive[positive.size() / 2];
  }
  // A few replicates estimate a standard error poorly; one that came out small by chance would
  // pull the curve to its point, so no point weighs more than one at the median error.
  for (auto& p : pts) p.standard_error = std::max(p.standard_error, floor);

  // Start: the linear fit of ln(-ln(1 - y)) = k ln x - k ln x0 over points with 0 < y < 1.
  double x0 = 0, k = 1;
  {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (const auto& p : pts)
      if (p.y > 0.01 && p.y < 0.99) {
        const double lx = std::log(p.x), ly = std::log(-std::log(1 - p.y));
        sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly, ++n;
      }
    if (n >= 2 && sxx * n - sx * sx > 0) {
      k = (n * sxy - sx * sy) / (n * sxx - sx * sx);
      const double b = (sy - k * sx) / n;
      if (k > 0) x0 = std::exp(-b / k);
    }
    if (!(k > 0) || !(x0 > 0) || !std::isfinite(x0)) {
      std::vector<double> xs;
      for (const auto& p : pts) xs.push_back(p.x);
      std::sort(xs.begin(), xs.end());
      x0 = xs[xs.size() / 2], k = 1;
    }
  }
  double chi2 = chi2Of(pts, x0, k), lambda = 1e-3;
  Eigen::Matrix2d a;
  for (int it = 0; it < 500; ++it) {
    a.setZero();
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    for (const auto& p : pts) {
      const Model m = model(p.x, x0, k);
      const Eigen::Vector2d j(m.d_x0, m.d_k);
      const double w = 1.0 / (p.standard_error * p.standard_error);
      a += w * j * j.transpose();
      g += w * (p.y - m.f) * j;
    }
    Eigen::Matrix2d damped = a;
    damped.diagonal() *= 1 + lambda;
    const Eigen::Vector2d step = damped.ldlt().solve(g);
    const double nx0 = x0 + step(0), nk = k + step(1);
    const double nchi2 = (nx0 > 0 && nk > 0) ? chi2Of(pts, nx0, nk) : INFINITY;
    if (nchi2 <= chi2) {
      const bool done = chi2 - nchi2 <= 1e-12 * (1 + chi2) && std::abs(step(0)) <= 1e-10 * x0 && std::abs(step(1)) <= 1e-10 * k;
      x0 = nx0, k = nk, chi2 = nchi2, lambda = std::max(lambda / 10, 1e-12);
      if (done) break;
    } else {
      lambda *= 10;
      if (lambda > 1e12) break;  // no step lowers chi^2: at the minimum to rounding
    }
  }
  a.setZero();
  for (const auto& p : pts) {
    const Model m = model(p.x, x0, k);
    const Eigen::Vector2d j(m.d_x0, m.d_k);
    a += (1.0 / (p.standard_error * p.standard_error)) * j * j.transpose();
  }
  if (std::abs(a.determinant()) < 1e-300)
    throw std::invalid_argument("the fit is degenerate (x0 and k cannot both be determined)");
  DesignFit fit;
  fit.variable = variable;
  fit.x0 = x0, fit.k = k, fit.chi2 = chi2;
  fit.n_points = pts.size(), fit.dof = pts.size() - 2;
  fit.reduced_chi2 = fit.dof ? chi2 / static_cast<double>(fit.dof) : 0.0;
  const Eigen::Matrix2d cov = a.inverse() * std::max(1.0, fit.reduced_chi2);
  fit.cov_x0x0 = cov(0, 0), fit.cov_x0k = cov(0, 1), fit.cov_kk = cov(1, 1);
  fit.t95 = tQuantile95(fit.dof);
  fit.x0_95 = {x0 - fit.t95 * std::sqrt(cov(0, 0)), x0 + fit.t95 * std::sqrt(cov(0, 0))};
  fit.k_95 = {k - fit.t95 * std::sqrt(cov(1, 1)), k + fit.t95 * std::sqrt(cov(1, 1))};
  fit.x_min = fit.x_max = pts.front().x;
  for (const auto& p : pts) {
    fit.x_min = std::min(fit.x_min, p.x), fit.x_max = std::max(fit.x_max, p.x);
    fit.residuals.push_back(p.y - model(p.x, x0, k).f);
  }
  fit.points = std::move(pts);
  return fit;
}

nlohmann::json designFitsJson(const std::vector<GroupSummary>& groups) {
  nlohmann::json out = {{"form", kForm}};
  for (const bool froude : {true, false}) {
    const char* name = froude ? "froude" : "h_over_d50";
    try {
      out[name] = fitDesignEquation(designPoints(groups, froude), name).toJson();
    } catch (const std::invalid_argument& e) {
      out[name] = {{"error", e.what()}};
    }
  }
  return out;
}

std::optional<Interval> meanInterval(double value, double stddev, std::size_t n) {
  if (n < 2) return std::nullopt;
  const double h = tQuantile95(n - 1) * stddev / std::sqrt(static_cast<double>(n));
  return Interval{value - h, value + h};
}

}  // namespace rocksweep::results
