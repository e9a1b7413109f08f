#include <rocksweep/engine/breakage/progeny_curve.hpp>

#include <algorithm>
#include <cmath>

#include <boost/math/special_functions/beta.hpp>

namespace rocksweep::engine::breakage {

double tnPercent(double t10_pct, double alpha, double beta) {
  const double x = std::clamp(t10_pct / 100.0, 0.0, 1.0);
  return 100.0 * boost::math::ibeta(alpha, beta, x);
}

ProgenyCurve::ProgenyCurve(double t10_pct, const TnFamily& family) : t10_pct_(std::clamp(t10_pct, 0.0, 100.0)) {
  // (n, passing) from the coarsest knot (n = 1) to the finest (n = 75).
  std::vector<std::pair<double, double>> knots{{1.0, 1.0}};
  auto tn = [&](std::size_t i) { return tnPercent(t10_pct_, family.alpha[i], family.beta[i]) / 100.0; };
  knots.emplace_back(2.0, tn(0));
  knots.emplace_back(4.0, tn(1));
  knots.emplace_back(10.0, t10_pct_ / 100.0);
  knots.emplace_back(25.0, tn(2));
  knots.emplace_back(50.0, tn(3));
  knots.emplace_back(75.0, tn(4));
  // Running minimum: passing must not grow as the size shrinks.
  for (std::size_t i = 1; i < knots.size(); ++i) knots[i].second = std::min(knots[i].second, knots[i - 1].second);
  for (auto it = knots.rbegin(); it != knots.rend(); ++it) {
    ln_x_.push_back(-std::log(it->first));
    passing_.push_back(std::clamp(it->second, 0.0, 1.0));
  }
  const double f75 = passing_[0], f50 = passing_[1];
  double m = 1.0;
  if (f75 > 0.0 && f50 > f75) m = std::log(f50 / f75) / std::log(75.0 / 50.0);
  tail_exponent_ = std::clamp(m, 0.5, 3.0);
}

double ProgenyCurve::passing(double size_ratio) const {
  if (!(size_ratio > 0.0)) return 0.0;
  if (size_ratio >= 1.0) return 1.0;
  const double lx = std::log(size_ratio);
  if (lx <= ln_x_.front()) return passing_.front() * std::pow(size_ratio * 75.0, tail_exponent_);
  const auto hi = static_cast<std::size_t>(std::upper_bound(ln_x_.begin(), ln_x_.end(), lx) - ln_x_.begin());
  const std::size_t lo = hi - 1;
  if (hi >= ln_x_.size()) return passing_.back();
  const double w = (lx - ln_x_[lo]) / (ln_x_[hi] - ln_x_[lo]);
  return passing_[lo] + w * (passing_[hi] - passing_[lo]);
}

double ProgenyCurve::ratioAtPassing(double fraction) const {
  const double f = std::clamp(fraction, 0.0, 1.0);
  if (f <= 0.0) return 0.0;
  if (f < passing_.front()) return std::pow(f / passing_.front(), 1.0 / tail_exponent_) / 75.0;
  for (std::size_t hi = 1; hi < passing_.size(); ++hi) {
    if (passing_[hi] >= f && passing_[hi] > passing_[hi - 1]) {
      const double w = (f - passing_[hi - 1]) / (passing_[hi] - passing_[hi - 1]);
      return std::exp(ln_x_[hi - 1] + w * (ln_x_[hi] - ln_x_[hi - 1]));
    }
  }
  return 1.0;
}

}  // namespace rocksweep::engine::breakage
