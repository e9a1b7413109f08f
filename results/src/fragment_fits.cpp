#include <rocksweep/results/fragment_fits.hpp>
#include <rocksweep/results/interval.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace rocksweep::results {

LineFit fitLine(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 2) throw std::invalid_argument("a line needs two points or more");
  const auto n = static_cast<double>(x.size());
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n;
  const double my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (!(sxx > 0.0)) throw std::invalid_argument("a line needs two distinct x");
  LineFit f;
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  f.r_squared = syy > 0.0 ? (sxy * sxy) / (sxx * syy) : 1.0;
  return f;
}

LineFitIntervals fitLineWithIntervals(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() < 3) throw std::invalid_argument("a line with intervals needs three points or more");
  LineFitIntervals out;
  out.line = fitLine(x, y);
  out.n = x.size();
  const auto n = static_cast<double>(x.size());
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n;
  double sxx = 0.0, sse = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    const double r = y[i] - out.line.intercept - out.line.slope * x[i];
    sse += r * r;
  }
  const double s2 = sse / (n - 2.0);
  const double se_slope = std::sqrt(s2 / sxx), se_intercept = std::sqrt(s2 * (1.0 / n + mx * mx / sxx));
  const double t = studentTQuantile(n - 2.0, 0.95);
  out.slope_low = out.line.slope - t * se_slope, out.slope_high = out.line.slope + t * se_slope;
  out.intercept_low = out.line.intercept - t * se_intercept, out.intercept_high = out.line.intercept + t * se_intercept;
  out.x_min = *std::min_element(x.begin(), x.end());
  out.x_max = *std::max_element(x.begin(), x.end());
  return out;
}

FragmentFits fitFragments(const std::vector<double>& volumes_m3, const std::vector<double>& diameters_m,
                          const std::vector<double>& masses_kg, double fines_mass_kg, double d_min_m) {
  FragmentFits out;
  // Number–volume: N(>= V) at each distinct volume is the count of volumes >= it.
  std::vector<double> v;
  for (const double x : volumes_m3)
    if (x > 0.0) v.push_back(x);
  std::sort(v.begin(), v.end(), std::greater<>());
  std::vector<double> lx, ly;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (k + 1 < v.size() && v[k + 1] == v[k]) continue;  // ties: the count that includes them all
    lx.push_back(std::log(v[k]));
    ly.push_back(std::log(static_cast<double>(k + 1)));
  }
  if (lx.size() >= 3) {
    const LineFit f = fitLine(lx, ly);
    PowerLawFit& p = out.number_volume;
    p.ok = true;
    p.coefficient = std::exp(f.intercept);
    p.exponent = -f.slope;
    p.r_squared = f.r_squared;
    p.n_points = lx.size();
    p.volume_min_m3 = v.back();
    p.volume_max_m3 = v.front();
  }

  // Rosin–Rammler: the mass CDF at each distinct diameter, fines finer than everything.
  std::vector<std::pair<double, double>> pieces;
  double total = fines_mass_kg;
  for (std::size_t i = 0; i < diameters_m.size() && i < masses_kg.size(); ++i) {
    if (diameters_m[i] > 0.0 && masses_kg[i] > 0.0) pieces.emplace_back(diameters_m[i], masses_kg[i]);
    total += masses_kg[i];
  }
  std::sort(pieces.begin(), pieces.end());
  std::vector<double> rx, ry;
  auto add = [&](double d, double passing) {
    if (d > 0.0 && passing > 0.0 && passing < 1.0 - 1e-12) {
      rx.push_back(std::log(d));
      ry.push_back(std::log(-std::log(1.0 - passing)));
    }
  };
  if (total > 0.0) {
    if (fines_mass_kg > 0.0 && d_min_m > 0.0) add(d_min_m, fines_mass_kg / total);
    double cum = fines_mass_kg;
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      cum += pieces[k].second;
      if (k + 1 < pieces.size() && pieces[k + 1].first == pieces[k].first) continue;
      add(pieces[k].first, cum / total);
    }
  }
  if (rx.size() >= 2) {
    try {
      const LineFit f = fitLine(rx, ry);
      if (f.slope > 0.0) {
        RosinRammlerFit& r = out.mass;
        r.ok = true;
        r.uniformity = f.slope;
        r.size_m = std::exp(-f.intercept / f.slope);
        r.r_squared = f.r_squared;
        r.n_points = rx.size();
      }
    } catch (const std::invalid_argument&) {
      // every point at one diameter: no fit
    }
  }
  return out;
}

}  // namespace rocksweep::results
