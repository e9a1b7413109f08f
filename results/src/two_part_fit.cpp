#include <rocksweep/results/two_part_fit.hpp>

#include <Eigen/Dense>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>

namespace rocksweep::results {
namespace {
// Named inside the anonymous namespace: the unity build compiles this file beside design_fit.cpp,
// whose file-local helpers (model, Params, ...) would otherwise clash.
namespace two_part_detail {

constexpr const char* kIncidenceForm = "P = 1 - exp(-a (d_i / 1 m)^b E), E = g H_i (J/kg)";
constexpr const char* kBreakageForm = "B_r|frag = B_inf [1 - exp(-(E (d_i / 1 m)^c / E0))], E = g H_i (J/kg)";
constexpr const char* kExpectedForm = "E[B_r] = P x B_r|frag";
constexpr double kZ95 = 1.959963984540054;            // standard normal 0.975 quantile
constexpr double kHalfChi2One95 = 1.920729410347062;  // chi^2_1(0.95) / 2
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- numerics of P = 1 - exp(-lambda), lambda = e^eta ---------------------------------------

double probabilityOf(double lambda) { return -std::expm1(-lambda); }
// log P without cancellation at either end.
double logProbability(double lambda) { return lambda > 1.0 ? std::log1p(-std::exp(-lambda)) : std::log(-std::expm1(-lambda)); }
// r = lambda / (e^lambda - 1), the score factor of a fragmented replicate (1 at 0, 0 at infinity).
double rOf(double lambda) {
  if (lambda < 1e-300) return 1.0;
  if (lambda > 700.0) return 0.0;
  return lambda / std::expm1(lambda);
}
// q = lambda / (1 - e^-lambda) - 1 >= 0 (series below 0.1: x/(1-e^-x) = 1 + x/2 + x^2/12 - x^4/720 + x^6/30240).
double qOf(double lambda) {
  if (lambda < 0.1) {
    const double l2 = lambda * lambda;
    return lambda / 2 + l2 / 12 - l2 * l2 / 720 + l2 * l2 * l2 / 30240;
  }
  return lambda / -std::expm1(-lambda) - 1.0;
}

// An open end (+-infinity) of a profile interval is null in JSON.
nlohmann::json jsonNumberOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
nlohmann::json jsonInterval(const Interval& i) {
  return nlohmann::json::array({jsonNumberOrNull(i.low), jsonNumberOrNull(i.high)});
}
nlohmann::json jsonMatrix(const std::vector<double>& c, std::size_t n) {
  nlohmann::json m = nlohmann::json::array();
  for (std::size_t r = 0; r < n; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (std::size_t k = 0; k < n; ++k) row.push_back(c[r * n + k]);
    m.push_back(row);
  }
  return m;
}
std::string fmt6(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// ---- incidence likelihood ----------------------------------------------------------------------

struct Obs {
  double ld, ln_e, n, k, ln_binom;
};

struct Incidence {
  std::vector<Obs> obs;
  int np = 1;

  double eta(const Obs& o, double alpha, double b) const { return alpha + b * o.ld + o.ln_e; }
  bool inBox(double alpha, double b) const {
    return std::abs(alpha) <= IncidenceFit::kMaxAbsLnA && std::abs(b) <= IncidenceFit::kMaxAbsB;
  }
  // log L (with the binomial coefficients); -inf outside the box.
  double logL(double alpha, double b) const {
    if (!inBox(alpha, b)) return -kInf;
    double s = 0;
    for (const auto& o : obs) {
      const double lambda = std::exp(eta(o, alpha, b));
      s += o.ln_binom;
      if (o.k > 0) s += o.k * logProbability(lambda);
      if (o.n > o.k) s -= (o.n - o.k) * lambda;
    }
    return std::isnan(s) ? -kInf : s;
  }
  // Score and observed information (of -log L) in (ln a, b), the first np components.
  void derivatives(double alpha, double b, Eigen::Vector2d* g, Eigen::Matrix2d* h) const {
    g->setZero(), h->setZero();
    for (const auto& o : obs) {
      const double lambda = std::exp(eta(o, alpha, b));
      const double r = rOf(lambda);
      const double s = (o.k > 0 ? o.k * r : 0.0) - (o.n > o.k ? (o.n - o.k) * lambda : 0.0);
      const double w = (o.n > o.k ? (o.n - o.k) * lambda : 0.0) + (o.k > 0 ? o.k * r * qOf(lambda) : 0.0);
      const Eigen::Vector2d x(1.0, o.ld);
      *g += s * x;
      *h += w * x * x.transpose();
    }
  }
  // max over the other parameter with parameter `j` held at v (np == 2), by 1-D damped Newton
  // from `start`; log L itself when np == 1.
  double profile(int j, double v, double start) const {
    if (np == 1) return logL(v, 0.0);
    auto at = [&](double x) { return j == 0 ? logL(v, x) : logL(x, v); };
    const int o = 1 - j;
    const double box = o == 0 ? IncidenceFit::kMaxAbsLnA : IncidenceFit::kMaxAbsB;
    double x = std::clamp(start, -box, box), f = at(x);
    for (int it = 0; it < 200; ++it) {
      Eigen::Vector2d g;
      Eigen::Matrix2d h;
      j == 0 ? derivatives(v, x, &g, &h) : derivatives(x, v, &g, &h);
      const double step = h(o, o) > 1e-300 ? g(o) / h(o, o) : (g(o) > 0 ? 1.0 : -1.0);
      double t = std::clamp(x + step, -box, box), ft = at(t);
      for (int k = 0; k < 60 && !(ft >= f); ++k) t = 0.5 * (x + t), ft = at(t);
      if (!(ft >= f)) break;
      const bool done = std::abs(t - x) <= 1e-12 * (1 + std::abs(x));
      x = t, f = ft;
      if (done) break;
    }
    return f;
  }
  // The end of the profile-likelihood interval of parameter j on side `side` (+1/-1).
  double profileEnd(int j, int side, const Eigen::Vector2d& hat, double ll_max, double wald_sd) const {
    const double target = ll_max - kHalfChi2One95;
    const double box = j == 0 ? IncidenceFit::kMaxAbsLnA : IncidenceFit::kMaxAbsB;
    const double other = hat(1 - j);
    double inside = hat(j), h = std::max(kZ95 * wald_sd, 1e-3), outside = hat(j) + side * h;
    for (;;) {
      if (std::abs(outside) >= box) {
        outside = side * box;
        if (profile(j, outside, other) > target) return side * kInf;
        break;
      }
      if (profile(j, outside, other) <= target) break;
      inside = outside, h *= 2, outside = hat(j) + side * h;
    }
    for (int it = 0; it < 200 && std::abs(outside - inside) > 1e-11 * (1 + std::abs(hat(j))); ++it) {
      const double mid = 0.5 * (inside + outside);
      (profile(j, mid, other) > target ? inside : outside) = mid;
    }
    return 0.5 * (inside + outside);
  }
};

// ---- B_r given fragmentation ---------------------------------------------------------------------

struct BModel {
  double f;
  Eigen::Vector3d grad;  // df/d(ln B_inf, ln E0, c)
};
BModel bModel(double ln_e, double ld, const Eigen::Vector3d& p) {
  const double u = std::exp(ln_e + p(2) * ld - p(1));
  const double bi = std::exp(p(0)), e = std::exp(-u);
  const double f = bi * -std::expm1(-u);
  return {f, Eigen::Vector3d(f, -bi * e * u, bi * e * u * ld)};
}

struct BData {
  std::vector<double> ln_e, ld, y, sigma;
  double chi2(const Eigen::Vector3d& p) const {
    double c = 0;
    for (std::size_t i = 0; i < y.size(); ++i) {
      const double r = (y[i] - bModel(ln_e[i], ld[i], p).f) / sigma[i];
      c += r * r;
    }
    return c;
  }
  Eigen::MatrixXd normal(const Eigen::Vector3d& p, int np, Eigen::VectorXd* g) const {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(np, np);
    if (g) *g = Eigen::VectorXd::Zero(np);
    for (std::size_t i = 0; i < y.size(); ++i) {
      const BModel m = bModel(ln_e[i], ld[i], p);
      const Eigen::VectorXd j = m.grad.head(np);
      const double w = 1.0 / (sigma[i] * sigma[i]);
      a += w * j * j.transpose();
      if (g) *g += w * (y[i] - m.f) * j;
    }
    return a;
  }
};

bool inBBox(const Eigen::Vector3d& p) {
  using F = FragmentedBreakageFit;
  return p(0) >= F::kMinLnBInf && p(0) <= F::kMaxLnBInf && p(1) >= F::kMinLnE0 && p(1) <= F::kMaxLnE0 &&
         std::abs(p(2)) <= F::kMaxAbsC;
}

// Levenberg-Marquardt from p (in place); returns chi^2.
double levenbergMarquardt(const BData& data, int np, Eigen::Vector3d* p) {
  double chi2 = data.chi2(*p), lambda = 1e-3;
  for (int it = 0; it < 2000; ++it) {
    Eigen::VectorXd g;
    Eigen::MatrixXd damped = data.normal(*p, np, &g);
    damped.diagonal() *= 1 + lambda;
    damped.diagonal().array() += 1e-300;
    const Eigen::VectorXd step = damped.ldlt().solve(g);
    Eigen::Vector3d trial = *p;
    trial.head(np) += step;
    const double nchi2 = inBBox(trial) && step.allFinite() ? data.chi2(trial) : kInf;
    if (nchi2 <= chi2) {
      bool done = chi2 - nchi2 <= 1e-14 * (1 + chi2);
      for (int i = 0; i < np; ++i) done = done && std::abs(step(i)) <= 1e-10 * std::max(1.0, std::abs((*p)(i)));
      *p = trial, chi2 = nchi2, lambda = std::max(lambda / 10, 1e-12);
      if (done) break;
    } else {
      lambda *= 10;
      if (lambda > 1e12) break;  // no step lowers chi^2: at the minimum to rounding
    }
  }
  return chi2;
}

// ---- bootstrap draws ---------------------------------------------------------------------------

// Normal deviate from raw bits (Box-Muller): bit-identical everywhere, unlike std::normal_distribution.
double normalDeviate(std::mt19937_64& rng) {
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

// A square root L (L L^T = C) of a covariance, from its eigen-decomposition (negative rounding
// eigenvalues clamped at 0).
Eigen::MatrixXd covarianceRoot(const std::vector<double>& c, std::size_t n) {
  Eigen::MatrixXd m(n, n);
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t k = 0; k < n; ++k) m(r, k) = 0.5 * (c[r * n + k] + c[k * n + r]);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
  return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

double quantileSorted(const std::vector<double>& s, double p) {
  const double h = (static_cast<double>(s.size()) - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= s.size()) return s.back();
  return s[lo] + (h - static_cast<double>(lo)) * (s[lo + 1] - s[lo]);
}

}  // namespace two_part_detail
}  // namespace

using namespace two_part_detail;

// ================================ IncidenceFit =====================================================

double IncidenceFit::linearPredictor(double d, double e) const { return ln_a + b * std::log(d / kSizeRef_m) + std::log(e); }

double IncidenceFit::probability(double d, double e) const { return probabilityOf(std::exp(linearPredictor(d, e))); }

Interval IncidenceFit::band(double d, double e) const {
  const double eta = linearPredictor(d, e);
  const Eigen::Vector2d x(1.0, std::log(d / kSizeRef_m));
  double var = covariance[0];
  if (n_params == 2) var += 2 * x(1) * covariance[1] + x(1) * x(1) * covariance[3];
  const double h = kZ95 * std::sqrt(std::max(0.0, var));
  return {probabilityOf(std::exp(eta - h)), probabilityOf(std::exp(eta + h))};
}

bool IncidenceFit::inRange(double d, double e) const {
  return e >= e_min * (1 - 1e-9) && e <= e_max * (1 + 1e-9) && d >= d_min_m * (1 - 1e-9) && d <= d_max_m * (1 + 1e-9);
}

nlohmann::json IncidenceFit::toJson() const {
  nlohmann::json pts = nlohmann::json::array();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    pts.push_back({{"block_diameter_m", p.block_diameter_m},
                   {"specific_energy_j_per_kg", p.specific_energy_j_per_kg},
                   {"replicates", p.replicates},
                   {"fragmented", p.fragmented},
                   {"incidence", static_cast<double>(p.fragmented) / static_cast<double>(p.replicates)},
                   {"fit", probability(p.block_diameter_m, p.specific_energy_j_per_kg)},
                   {"deviance_residual", deviance_residuals[i]},
                   {"pearson_residual", pearson_residuals[i]}});
  }
  double p_value = 1.0;
  if (dof > 0) p_value = boost::math::cdf(boost::math::complement(boost::math::chi_squared(static_cast<double>(dof)), deviance));
  nlohmann::json j = {
      {"form", kIncidenceForm},
      {"a", a},
      {"a_95", jsonInterval(a_95)},
      {"ln_a", ln_a},
      {"ln_a_95", jsonInterval(ln_a_95)},
      {"ln_a_wald95", jsonInterval(ln_a_wald95)},
      {"b", b},
      {"block_size_term", block_size_term},
      {"block_size_reference_m", kSizeRef_m},
      {"parameters", block_size_term ? nlohmann::json{"ln_a", "b"} : nlohmann::json{"ln_a"}},
      {"covariance", jsonMatrix(covariance, n_params)},
      {"log_likelihood", log_likelihood},
      {"deviance", deviance},
      {"deviance_p_value", p_value},
      {"n_points", n_points},
      {"dof", dof},
      {"validity_range_j_per_kg", {e_min, e_max}},
      {"block_size_range_m", {d_min_m, d_max_m}},
      {"method",
       "binomial maximum likelihood (damped Newton on the observed information); covariance the inverse observed "
       "Fisher information; 95 % intervals of ln a and b by profile likelihood (null: open to the search box), "
       "Wald beside them; band of P: Wald interval of eta = ln a + b ln(d_i/1 m) + ln E through P = 1 - exp(-e^eta); "
       "b fitted only with two or more block sizes (else 0)"},
      {"points", pts}};
  if (block_size_term) j["b_95"] = jsonInterval(b_95), j["b_wald95"] = jsonInterval(b_wald95);
  return j;
}

IncidenceFit fitIncidence(const std::vector<IncidencePoint>& input) {
  if (input.size() < 2)
    throw std::invalid_argument("the incidence fit needs at least 2 points, has " + std::to_string(input.size()));
  std::set<double> sizes;
  Incidence lik;
  double sum_k = 0, sum_n = 0, sum_ln_e = 0;
  for (const auto& p : input) {
    if (!(p.block_diameter_m > 0) || !std::isfinite(p.block_diameter_m))
      throw std::invalid_argument("a point has a block size <= 0 or not finite");
    if (!(p.specific_energy_j_per_kg > 0) || !std::isfinite(p.specific_energy_j_per_kg))
      throw std::invalid_argument("a point has a specific impact energy <= 0 or not finite");
    if (p.replicates == 0) throw std::invalid_argument("a point has no replicates");
    if (p.fragmented > p.replicates) throw std::invalid_argument("a point has more fragmented replicates than replicates");
    sizes.insert(p.block_diameter_m);
    const double n = static_cast<double>(p.replicates), k = static_cast<double>(p.fragmented);
    lik.obs.push_back({std::log(p.block_diameter_m / IncidenceFit::kSizeRef_m), std::log(p.specific_energy_j_per_kg), n, k,
                       std::lgamma(n + 1) - std::lgamma(k + 1) - std::lgamma(n - k + 1)});
    sum_k += k, sum_n += n, sum_ln_e += n * std::log(p.specific_energy_j_per_kg);
  }
  if (sum_k == 0)
    throw std::invalid_argument("no replicate fragmented at any point: the data hold no information on the incidence's slope");
  if (sum_k == sum_n)
    throw std::invalid_argument(
        "every replicate fragmented at every point: the data hold no information on the incidence's slope");
  const bool size_term = sizes.size() >= 2;
  lik.np = size_term ? 2 : 1;
  const int np = lik.np;

  // Start: b = 0 and the pooled incidence at the mean ln E.
  Eigen::Vector2d th(std::log(-std::log1p(-sum_k / sum_n)) - sum_ln_e / sum_n, 0.0);
  double ll = lik.logL(th(0), th(1)), mu = 0.0;
  bool converged = false;
  for (int it = 0; it < 500 && !converged; ++it) {
    Eigen::Vector2d g;
    Eigen::Matrix2d h;
    lik.derivatives(th(0), th(1), &g, &h);
    const Eigen::MatrixXd hn = h.topLeftCorner(np, np);
    const Eigen::VectorXd gn = g.head(np);
    const double scale = hn.diagonal().maxCoeff();
    // Converged when the undamped Newton step is negligible (1e-7: about where log L stops resolving
    // a gain; never at a maximum at infinity, where the step stays of order one as the information
    // fades).
    Eigen::MatrixXd reg = hn;
    reg.diagonal().array() += 1e-14 * scale + 1e-300;
    const Eigen::VectorXd newton = reg.ldlt().solve(gn);
    if (newton.allFinite() && newton.cwiseAbs().maxCoeff() <= 1e-7 * (1 + th.head(np).cwiseAbs().maxCoeff())) {
      converged = true;
      break;
    }
    for (;;) {
      Eigen::MatrixXd damped = hn;
      damped.diagonal().array() += mu * scale + 1e-14 * scale + 1e-300;
      const Eigen::VectorXd step = damped.ldlt().solve(gn);
      Eigen::Vector2d trial = th;
      trial.head(np) += step;
      const double lt = step.allFinite() ? lik.logL(trial(0), trial(1)) : -kInf;
      if (lt >= ll) {
        th = trial, ll = lt, mu = mu < 1e-9 ? 0.0 : mu / 10;
        break;
      }
      mu = std::max(mu * 10, 1e-6);
      if (mu > 1e20) break;
    }
    if (mu > 1e20) {
      // No step raises log L: at the maximum to rounding where the Newton step is small (a maximum
      // at infinity keeps a step of order one).
      converged = newton.allFinite() && newton.cwiseAbs().maxCoeff() <= 1e-5 * (1 + th.head(np).cwiseAbs().maxCoeff());
      break;
    }
  }
  const bool at_edge = std::abs(th(0)) > 0.9 * IncidenceFit::kMaxAbsLnA || std::abs(th(1)) > 0.9 * IncidenceFit::kMaxAbsB;
  if (at_edge)
    throw std::invalid_argument("no fit: the incidence likelihood keeps rising to the edge of its search box (ln a = " +
                                fmt6(th(0)) + ", b = " + fmt6(th(1)) +
                                "): the outcomes are separated (e.g. by block size), so the points do not determine the "
                                "parameters");
  if (!converged) throw std::invalid_argument("no fit: the incidence maximum likelihood did not converge");

  Eigen::Vector2d g;
  Eigen::Matrix2d h;
  lik.derivatives(th(0), th(1), &g, &h);
  const Eigen::MatrixXd info = h.topLeftCorner(np, np);
  Eigen::FullPivLU<Eigen::MatrixXd> lu(info);
  if (!lu.isInvertible() || !(std::abs(info.determinant()) > 1e-300))
    throw std::invalid_argument("the incidence fit is degenerate (its parameters cannot all be determined)");
  const Eigen::MatrixXd cov = lu.inverse();

  IncidenceFit fit;
  fit.ln_a = th(0), fit.a = std::exp(th(0)), fit.b = size_term ? th(1) : 0.0;
  fit.block_size_term = size_term;
  fit.n_params = static_cast<std::size_t>(np);
  for (int r = 0; r < np; ++r)
    for (int c = 0; c < np; ++c) fit.covariance.push_back(cov(r, c));
  fit.log_likelihood = ll;
  fit.n_points = input.size(), fit.dof = input.size() - fit.n_params;
  const double sd_a = std::sqrt(std::max(0.0, cov(0, 0)));
  fit.ln_a_wald95 = {th(0) - kZ95 * sd_a, th(0) + kZ95 * sd_a};
  fit.ln_a_95 = {lik.profileEnd(0, -1, th, ll, sd_a), lik.profileEnd(0, +1, th, ll, sd_a)};
  fit.a_95 = {std::exp(fit.ln_a_95.low), std::exp(fit.ln_a_95.high)};
  if (size_term) {
    const double sd_b = std::sqrt(std::max(0.0, cov(1, 1)));
    fit.b_wald95 = {th(1) - kZ95 * sd_b, th(1) + kZ95 * sd_b};
    fit.b_95 = {lik.profileEnd(1, -1, th, ll, sd_b), lik.profileEnd(1, +1, th, ll, sd_b)};
  }
  fit.d_min_m = *sizes.begin(), fit.d_max_m = *sizes.rbegin();
  fit.e_min = fit.e_max = input.front().specific_energy_j_per_kg;
  double saturated = 0;
  for (std::size_t i = 0; i < input.size(); ++i) {
    const auto& o = lik.obs[i];
    const auto& p = input[i];
    fit.e_min = std::min(fit.e_min, p.specific_energy_j_per_kg), fit.e_max = std::max(fit.e_max, p.specific_energy_j_per_kg);
    const double lambda = std::exp(lik.eta(o, th(0), th(1))), prob = probabilityOf(lambda);
    // Per-point deviance 2 [k ln(k / nP) + (n-k) ln((n-k) / n(1-P))], 0 ln 0 = 0, ln(1-P) = -lambda.
    double dev = 0, sat = o.ln_binom;
    if (o.k > 0) dev += o.k * (std::log(o.k / o.n) - logProbability(lambda)), sat += o.k * std::log(o.k / o.n);
    if (o.n > o.k) dev += (o.n - o.k) * (std::log((o.n - o.k) / o.n) + lambda), sat += (o.n - o.k) * std::log((o.n - o.k) / o.n);
    dev = std::max(0.0, 2 * dev);
    saturated += sat;
    const double diff = o.k - o.n * prob;
    const double dres = std::copysign(std::sqrt(dev), diff);
    fit.deviance_residuals.push_back(dres);
    const double var = o.n * prob * std::exp(-lambda);
    fit.pearson_residuals.push_back(var > 0 ? diff / std::sqrt(var) : dres);
  }
  fit.deviance = std::max(0.0, 2 * (saturated - ll));
  fit.points = input;
  return fit;
}

// ============================ FragmentedBreakageFit =================================================

double FragmentedBreakageFit::value(double d, double e) const {
  return bModel(std::log(e), std::log(d / kSizeRef_m), Eigen::Vector3d(std::log(b_inf), std::log(e0), c)).f;
}

Interval FragmentedBreakageFit::band(double d, double e) const {
  const BModel m = bModel(std::log(e), std::log(d / kSizeRef_m), Eigen::Vector3d(std::log(b_inf), std::log(e0), c));
  if (!(m.f > 0)) return {0.0, 0.0};
  if (!(m.f < 1)) return {1.0, 1.0};
  const auto np = static_cast<Eigen::Index>(n_params);
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> cv(covariance.data(), np, np);
  const Eigen::VectorXd j = m.grad.head(np) / (m.f * (1 - m.f));  // d logit(B) / d params
  const double logit = std::log(m.f) - std::log1p(-m.f), h = t95 * std::sqrt(std::max(0.0, j.dot(cv * j)));
  auto expit = [](double x) { return x >= 0 ? 1 / (1 + std::exp(-x)) : std::exp(x) / (1 + std::exp(x)); };
  return {expit(logit - h), expit(logit + h)};
}

bool FragmentedBreakageFit::inRange(double d, double e) const {
  return e >= e_min * (1 - 1e-9) && e <= e_max * (1 + 1e-9) && d >= d_min_m * (1 - 1e-9) && d <= d_max_m * (1 + 1e-9);
}

nlohmann::json FragmentedBreakageFit::toJson() const {
  nlohmann::json pts = nlohmann::json::array();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    pts.push_back({{"block_diameter_m", p.block_diameter_m},
                   {"specific_energy_j_per_kg", p.specific_energy_j_per_kg},
                   {"mean_br", p.mean_br},
                   {"standard_error", p.standard_error},
                   {"fragmented", p.fragmented},
                   {"fit", value(p.block_diameter_m, p.specific_energy_j_per_kg)},
                   {"residual", residuals[i]},
                   {"normalized_residual", normalized_residuals[i]}});
  }
  nlohmann::json j = {
      {"form", kBreakageForm},
      {"b_inf", b_inf},
      {"b_inf_95", jsonInterval(b_inf_95)},
      {"e0_j_per_kg", e0},
      {"e0_95", jsonInterval(e0_95)},
      {"c", c},
      {"block_size_term", block_size_term},
      {"block_size_reference_m", kSizeRef_m},
      {"parameters", block_size_term ? nlohmann::json{"ln_b_inf", "ln_e0", "c"} : nlohmann::json{"ln_b_inf", "ln_e0"}},
      {"covariance", jsonMatrix(covariance, n_params)},
      {"chi2", chi2},
      {"reduced_chi2", reduced_chi2},
      {"t95", t95},
      {"sigma_floor", sigma_floor},
      {"covariance_from_scatter", covariance_from_scatter},
      {"n_points", n_points},
      {"dof", dof},
      {"validity_range_j_per_kg", {e_min, e_max}},
      {"block_size_range_m", {d_min_m, d_max_m}},
      {"data_upper_bound", data_upper_bound},
      {"plateau_beyond_data", plateau_beyond_data},
      {"plateau_note", plateau_note},
      {"method",
       "weighted least squares (Levenberg-Marquardt) to the mean B_r of the fragmented replicates, sigma the standard "
       "error floored at the median standard error (a point with one fragmented replicate gets the floor); covariance "
       "scaled by the reduced chi^2 when > 1; 95 % intervals with Student's t, n - p dof; band: delta method on "
       "logit(B); c fitted only with two or more block sizes (else 0); plateau_beyond_data when B_inf exceeds "
       "max_i (y_i + t95 sigma_i)"},
      {"points", pts}};
  if (block_size_term) j["c_95"] = jsonInterval(c_95);
  return j;
}

FragmentedBreakageFit fitFragmentedBreakage(const std::vector<FragmentedBreakagePoint>& input) {
  std::set<double> sizes;
  for (const auto& p : input) {
    if (!(p.block_diameter_m > 0) || !std::isfinite(p.block_diameter_m))
      throw std::invalid_argument("a point has a block size <= 0 or not finite");
    if (!(p.specific_energy_j_per_kg > 0) || !std::isfinite(p.specific_energy_j_per_kg))
      throw std::invalid_argument("a point has a specific impact energy <= 0 or not finite");
    if (!std::isfinite(p.mean_br) || p.mean_br < 0 || p.mean_br > 1)
      throw std::invalid_argument("a point has a mean B_r outside [0, 1]");
    if (!(p.standard_error >= 0) || !std::isfinite(p.standard_error))
      throw std::invalid_argument("a point has a negative or non-finite standard error");
    if (p.fragmented == 0)
      throw std::invalid_argument("a point has no fragmented replicate (B_r given fragmentation is undefined)");
    sizes.insert(p.block_diameter_m);
  }
  const bool size_term = sizes.size() >= 2;
  const int np = size_term ? 3 : 2;
  if (input.size() < static_cast<std::size_t>(np) + 1)
    throw std::invalid_argument("B_r given fragmentation needs at least " + std::to_string(np + 1) + " points for " +
                                std::to_string(np) + " parameters, has " + std::to_string(input.size()));

  std::vector<double> positive;
  for (const auto& p : input)
    if (p.standard_error > 0 && p.fragmented >= 2) positive.push_back(p.standard_error);
  const bool from_scatter = positive.empty();
  double floor = 1.0;  // no standard error anywhere: equal weights, the scatter sets the scale
  if (!from_scatter) {
    std::nth_element(positive.begin(), positive.begin() + static_cast<long>(positive.size() / 2), positive.end());
    floor = positive[positive.size() / 2];
  }
  BData data;
  std::vector<FragmentedBreakagePoint> pts = input;
  double y_max = 0;
  for (auto& p : pts) {
    // One fragmented replicate has no standard error; identical replicates have 0: both get the floor.
    p.standard_error = from_scatter ? floor : std::max(p.fragmented >= 2 ? p.standard_error : 0.0, floor);
    data.ln_e.push_back(std::log(p.specific_energy_j_per_kg));
    data.ld.push_back(std::log(p.block_diameter_m / FragmentedBreakageFit::kSizeRef_m));
    data.y.push_back(p.mean_br);
    data.sigma.push_back(p.standard_error);
    y_max = std::max(y_max, p.mean_br);
  }
  if (!(y_max > 0)) throw std::invalid_argument("every mean B_r given fragmentation is 0");

  // Starts: plateaus a little and well above the highest mean; E0 the median E / u that puts each
  // point on the curve (c = 0); the lowest chi^2 wins.
  Eigen::Vector3d best(0, 0, 0);
  double best_chi2 = kInf;
  for (const double factor : {1.05, 1.3, 2.0, 4.0}) {
    const double bi = std::min(factor * y_max, 1.0);
    std::vector<double> e0s;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double frac = std::clamp(data.y[i] / bi, 1e-6, 1 - 1e-6);
      e0s.push_back(data.ln_e[i] - std::log(-std::log1p(-frac)));
    }
    std::nth_element(e0s.begin(), e0s.begin() + static_cast<long>(e0s.size() / 2), e0s.end());
    Eigen::Vector3d p(std::log(bi),
                      std::clamp(e0s[e0s.size() / 2], FragmentedBreakageFit::kMinLnE0 + 1, FragmentedBreakageFit::kMaxLnE0 - 1),
                      0.0);
    const double c2 = levenbergMarquardt(data, np, &p);
    if (c2 < best_chi2) best_chi2 = c2, best = p;
  }
  if (!std::isfinite(best_chi2)) throw std::invalid_argument("no fit: B_r given fragmentation did not converge");
  const Eigen::Vector3d& p = best;
  using F = FragmentedBreakageFit;
  constexpr double kEdge = 1e-3;
  if (p(0) > F::kMaxLnBInf - kEdge || p(0) < F::kMinLnBInf + kEdge || p(1) > F::kMaxLnE0 - kEdge || p(1) < F::kMinLnE0 + kEdge ||
      std::abs(p(2)) > F::kMaxAbsC - kEdge)
    throw std::invalid_argument(
        "no fit: the B_r-given-fragmentation least-squares minimum runs to the edge of its search box (B_inf = " +
        fmt6(std::exp(p(0))) + ", E0 = " + fmt6(std::exp(p(1))) + " J/kg, c = " + fmt6(p(2)) +
        "): the points do not determine a plateau (B_r still rising in proportion to E?)");
  if (p(0) > 0)
    throw std::invalid_argument("no fit: the fitted plateau B_inf = " + fmt6(std::exp(p(0))) +
                                " is above B_r = 1: the points do not determine a plateau (B_r still rising at the end of "
                                "the data)");
  const Eigen::MatrixXd a = data.normal(p, np, nullptr);
  Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
  if (!lu.isInvertible() || !(std::abs(a.determinant()) > 1e-300))
    throw std::invalid_argument("the B_r-given-fragmentation fit is degenerate (its parameters cannot all be determined)");

  F fit;
  fit.b_inf = std::exp(p(0)), fit.e0 = std::exp(p(1)), fit.c = size_term ? p(2) : 0.0;
  fit.block_size_term = size_term;
  fit.n_params = static_cast<std::size_t>(np);
  fit.chi2 = best_chi2, fit.sigma_floor = floor, fit.covariance_from_scatter = from_scatter;
  fit.n_points = pts.size(), fit.dof = pts.size() - fit.n_params;
  fit.reduced_chi2 = best_chi2 / static_cast<double>(fit.dof);
  const Eigen::MatrixXd cov = lu.inverse() * (from_scatter ? fit.reduced_chi2 : std::max(1.0, fit.reduced_chi2));
  for (int r = 0; r < np; ++r)
    for (int c = 0; c < np; ++c) fit.covariance.push_back(cov(r, c));
  fit.t95 = boost::math::quantile(boost::math::students_t(static_cast<double>(fit.dof)), 0.975);
  auto interval = [&](int i) {
    const double h = fit.t95 * std::sqrt(std::max(0.0, cov(i, i)));
    return Interval{p(i) - h, p(i) + h};
  };
  const Interval lb = interval(0), le = interval(1);
  fit.b_inf_95 = {std::exp(lb.low), std::exp(lb.high)}, fit.e0_95 = {std::exp(le.low), std::exp(le.high)};
  if (size_term) fit.c_95 = interval(2);
  fit.d_min_m = *sizes.begin(), fit.d_max_m = *sizes.rbegin();
  fit.e_min = fit.e_max = pts.front().specific_energy_j_per_kg;
  const double scale = from_scatter ? std::sqrt(fit.reduced_chi2) : 1.0;  // sigma as the covariance uses it
  fit.data_upper_bound = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    fit.e_min = std::min(fit.e_min, pts[i].specific_energy_j_per_kg),
    fit.e_max = std::max(fit.e_max, pts[i].specific_energy_j_per_kg);
    const double r = data.y[i] - bModel(data.ln_e[i], data.ld[i], p).f;
    fit.residuals.push_back(r);
    fit.normalized_residuals.push_back(r / data.sigma[i]);
    fit.data_upper_bound = std::max(fit.data_upper_bound, data.y[i] + fit.t95 * scale * data.sigma[i]);
  }
  fit.plateau_beyond_data = fit.b_inf > fit.data_upper_bound;
  fit.plateau_note = fit.plateau_beyond_data
                         ? "no plateau within the data: B_inf = " + fmt6(fit.b_inf) +
                               " exceeds the highest upper 95 % bound of the points, " + fmt6(fit.data_upper_bound) +
                               "; B_r given fragmentation is still rising at the end of the data and B_inf is an "
                               "extrapolation"
                         : "the plateau B_inf = " + fmt6(fit.b_inf) + " lies within the data (highest upper 95 % bound " +
                               fmt6(fit.data_upper_bound) + ")";
  fit.points = std::move(pts);
  return fit;
}

// ================================== TwoPartFit =====================================================

TwoPartFit combineTwoPart(IncidenceFit incidence, FragmentedBreakageFit breakage, double gravity) {
  TwoPartFit out;
  out.incidence = std::move(incidence), out.breakage = std::move(breakage), out.gravity = gravity;
  const std::size_t np_p = out.incidence.n_params, np_b = out.breakage.n_params, dim = np_p + np_b;
  const Eigen::MatrixXd lp = covarianceRoot(out.incidence.covariance, np_p), lb = covarianceRoot(out.breakage.covariance, np_b);
  Eigen::VectorXd hp(np_p), hb(np_b);
  hp(0) = out.incidence.ln_a;
  if (np_p == 2) hp(1) = out.incidence.b;
  hb(0) = std::log(out.breakage.b_inf), hb(1) = std::log(out.breakage.e0);
  if (np_b == 3) hb(2) = out.breakage.c;
  std::mt19937_64 rng(TwoPartFit::kBootstrapSeed);
  out.draws.reserve(TwoPartFit::kBootstrapDraws * dim);
  const std::size_t nu = out.breakage.dof;
  for (std::size_t s = 0; s < TwoPartFit::kBootstrapDraws; ++s) {
    Eigen::VectorXd zp(np_p), zb(np_b);
    for (std::size_t i = 0; i < np_p; ++i) zp(static_cast<Eigen::Index>(i)) = normalDeviate(rng);
    for (std::size_t i = 0; i < np_b; ++i) zb(static_cast<Eigen::Index>(i)) = normalDeviate(rng);
    double chi2 = 0;
    for (std::size_t i = 0; i < nu; ++i) {
      const double z = normalDeviate(rng);
      chi2 += z * z;
    }
    const double t_scale = chi2 > 0 ? std::sqrt(static_cast<double>(nu) / chi2) : 1.0;
    const Eigen::VectorXd tp = hp + lp * zp, tb = hb + t_scale * (lb * zb);
    for (std::size_t i = 0; i < np_p; ++i) out.draws.push_back(tp(static_cast<Eigen::Index>(i)));
    for (std::size_t i = 0; i < np_b; ++i) out.draws.push_back(tb(static_cast<Eigen::Index>(i)));
  }
  return out;
}

TwoPartFit fitTwoPart(const std::vector<IncidencePoint>& incidence, const std::vector<FragmentedBreakagePoint>& breakage,
                      double gravity) {
  IncidenceFit fi;
  FragmentedBreakageFit fb;
  try {
    fi = fitIncidence(incidence);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("incidence: ") + e.what());
  }
  try {
    fb = fitFragmentedBreakage(breakage);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("B_r given fragmentation: ") + e.what());
  }
  return combineTwoPart(std::move(fi), std::move(fb), gravity);
}

double TwoPartFit::value(double d, double e) const { return probability(d, e) * breakageGivenFragmentation(d, e); }

Interval TwoPartFit::interval(double d, double e) const {
  const std::size_t np_p = incidence.n_params, np_b = breakage.n_params, dim = np_p + np_b;
  const double ld = std::log(d / IncidenceFit::kSizeRef_m), ln_e = std::log(e);
  std::vector<double> v;
  v.reserve(draws.size() / dim);
  for (std::size_t s = 0; s + dim <= draws.size(); s += dim) {
    const double* t = &draws[s];
    const double pr = probabilityOf(std::exp(t[0] + (np_p == 2 ? t[1] * ld : 0.0) + ln_e));
    const double* u = t + np_p;
    const double br = std::min(1.0, std::exp(u[0]) * -std::expm1(-std::exp(ln_e + (np_b == 3 ? u[2] * ld : 0.0) - u[1])));
    v.push_back(std::clamp(pr * br, 0.0, 1.0));
  }
  if (v.empty()) return {value(d, e), value(d, e)};
  std::sort(v.begin(), v.end());
  return {quantileSorted(v, 0.025), quantileSorted(v, 0.975)};
}

std::string TwoPartFit::formulaText() const {
  return "P = 1 - exp(-a (d_i/1 m)^b g H), a = " + fmt6(incidence.a) + " 1/(J/kg), b = " + fmt6(incidence.b) +
         "; B_r|frag = B_inf [1 - exp(-(g H (d_i/1 m)^c / E0))], B_inf = " + fmt6(breakage.b_inf) +
         ", E0 = " + fmt6(breakage.e0) + " J/kg, c = " + fmt6(breakage.c) + "; E[B_r] = P x B_r|frag; g = " + fmt6(gravity) +
         " m/s^2; valid for g H in [" + fmt6(std::max(incidence.e_min, breakage.e_min)) + ", " +
         fmt6(std::min(incidence.e_max, breakage.e_max)) + "] J/kg, d_i in [" +
         fmt6(std::max(incidence.d_min_m, breakage.d_min_m)) + ", " + fmt6(std::min(incidence.d_max_m, breakage.d_max_m)) + "] m";
}

nlohmann::json TwoPartFit::toJson() const {
  return {{"form", std::string(kIncidenceForm) + "; " + kBreakageForm + "; " + kExpectedForm},
          {"formula_text", formulaText()},
          {"gravity_m_per_s2", gravity},
          {"incidence", incidence.toJson()},
          {"breakage_given_fragmentation", breakage.toJson()},
          {"expected",
           {{"form", kExpectedForm},
            {"interval_method",
             "deterministic parametric bootstrap: incidence parameters from N(estimate, covariance), B|frag parameters from "
             "a multivariate Student t (fit dof), each draw's B|frag capped at 1; 2.5 % and 97.5 % quantiles of P x B"},
            {"bootstrap_draws", kBootstrapDraws},
            {"bootstrap_seed", kBootstrapSeed}}},
          {"validity_range_j_per_kg", {std::max(incidence.e_min, breakage.e_min), std::min(incidence.e_max, breakage.e_max)}},
          {"block_size_range_m", {std::max(incidence.d_min_m, breakage.d_min_m), std::min(incidence.d_max_m, breakage.d_max_m)}}};
}

}  // namespace rocksweep::results
