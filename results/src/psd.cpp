#include <rocksweep/results/psd.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace rocksweep::results {

namespace {

// (size, mass) pieces sorted by size, sizes clamped to the block; returns the total mass.
double sortedPieces(const std::vector<double>& diameters_m, const std::vector<double>& masses_kg, double fines_mass_kg,
                    double block_diameter_m, std::vector<std::pair<double, double>>& pieces) {
  if (diameters_m.size() != masses_kg.size()) {
    throw std::invalid_argument("fragment diameters and masses differ in length");
  }
  if (!(fines_mass_kg >= 0.0)) throw std::invalid_argument("negative fines mass");
  pieces.clear();
  pieces.reserve(diameters_m.size());
  double total = fines_mass_kg;
  for (std::size_t i = 0; i < diameters_m.size(); ++i) {
    if (!(masses_kg[i] >= 0.0) || !(diameters_m[i] > 0.0)) {
      throw std::invalid_argument("fragment with non-positive size or negative mass");
    }
    pieces.emplace_back(std::min(diameters_m[i], block_diameter_m), masses_kg[i]);
    total += masses_kg[i];
  }
  if (!(total > 0.0)) throw std::invalid_argument("fragments and fines have zero total mass");
  std::sort(pieces.begin(), pieces.end());
  return total;
}

}  // namespace

PsdCurve PsdCurve::fromFragments(const std::vector<double>& diameters_m, const std::vector<double>& masses_kg,
                                 double fines_mass_kg, double fines_size_m, double block_diameter_m) {
  std::vector<std::pair<double, double>> pieces;
  const double total = sortedPieces(diameters_m, masses_kg, fines_mass_kg, block_diameter_m, pieces);
  PsdCurve c;
  const double fines_fraction = fines_mass_kg / total;
  const bool fines_have_size =
      fines_size_m > 0.0 && fines_mass_kg > 0.0 && (pieces.empty() || fines_size_m < pieces.front().first);
  if (fines_have_size) {
    c.sizes_m_.push_back(fines_size_m);
    c.passing_.push_back(fines_fraction);
  } else {
    c.passing_below_ = fines_fraction;
  }
  double cumulative = fines_mass_kg;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    cumulative += pieces[i].second;
    // Equal sizes form one step; the last one of a run carries the cumulative mass.
    if (i + 1 < pieces.size() && pieces[i + 1].first == pieces[i].first) continue;
    c.sizes_m_.push_back(pieces[i].first);
    c.passing_.push_back(std::min(1.0, cumulative / total));
  }
  if (c.sizes_m_.empty()) c.passing_below_ = 1.0;  // only fines: everything passes any size
  c.hold_.assign(c.sizes_m_.empty() ? 0 : c.sizes_m_.size() - 1, true);
  return c;
}

PsdCurve PsdCurve::fromFragmentsWithFinesShape(const std::vector<double>& diameters_m, const std::vector<double>& masses_kg,
                                               double fines_mass_kg, double fines_size_m, double block_diameter_m,
                                               const PsdCurve& below) {
  if (!(fines_size_m > 0.0 && fines_size_m < block_diameter_m) || below.sizes_m().empty()) {
    return fromFragments(diameters_m, masses_kg, fines_mass_kg, fines_size_m, block_diameter_m);
  }
  std::vector<std::pair<double, double>> pieces;
  const double total = sortedPieces(diameters_m, masses_kg, fines_mass_kg, block_diameter_m, pieces);
  // Exact at d_min: every fines record lies below it, plus the fragments not larger than it.
  double cumulative = fines_mass_kg;
  std::size_t i = 0;
  for (; i < pieces.size() && pieces[i].first <= fines_size_m; ++i) cumulative += pieces[i].second;
  const double at_d_min = std::min(1.0, cumulative / total);

  PsdCurve c;
  c.passing_below_ = std::min(below.passingBelow(), at_d_min);
  for (std::size_t k = 0; k < below.sizes_m().size() && below.sizes_m()[k] < fines_size_m; ++k) {
    c.sizes_m_.push_back(below.sizes_m()[k]);
    c.passing_.push_back(std::min(below.passing()[k], at_d_min));
    c.hold_.push_back(false);  // sampled shape up to (and into) d_min
  }
  c.sizes_m_.push_back(fines_size_m);
  c.passing_.push_back(at_d_min);
  for (; i < pieces.size(); ++i) {
    cumulative += pieces[i].second;
    if (i + 1 < pieces.size() && pieces[i + 1].first == pieces[i].first) continue;
    c.hold_.push_back(true);  // exact steps from d_min up
    c.sizes_m_.push_back(pieces[i].first);
    c.passing_.push_back(std::min(1.0, cumulative / total));
  }
  return c;
}

PsdCurve PsdCurve::fromSamples(std::vector<double> sizes_m, std::vector<double> passing) {
  if (sizes_m.size() != passing.size() || sizes_m.empty()) {
    throw std::invalid_argument("psd needs matching, non-empty size and passing lists");
  }
  std::vector<std::pair<double, double>> pts;
  for (std::size_t i = 0; i < sizes_m.size(); ++i) {
    if (!(sizes_m[i] > 0.0) || !std::isfinite(sizes_m[i]) || !std::isfinite(passing[i])) {
      throw std::invalid_argument("psd point with non-positive size or non-finite value");
    }
    pts.emplace_back(sizes_m[i], std::clamp(passing[i], 0.0, 1.0));
  }
  std::stable_sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  PsdCurve c;
  double running_max = 0.0;
  for (const auto& [d, f] : pts) {
    running_max = std::max(running_max, f);  // a CDF cannot decrease
    if (!c.sizes_m_.empty() && c.sizes_m_.back() == d) {
      c.passing_.back() = running_max;
    } else {
      c.sizes_m_.push_back(d);
      c.passing_.push_back(running_max);
    }
  }
  c.passing_below_ = c.passing_.front();  // nothing known below the first sample: hold it
  c.hold_.assign(c.sizes_m_.size() - 1, false);
  return c;
}

bool PsdCurve::isStep() const {
  return std::all_of(hold_.begin(), hold_.end(), [](bool h) { return h; });
}

double PsdCurve::passingAt(double size_m) const {
  // First point with size > d.
  const auto it = std::upper_bound(sizes_m_.begin(), sizes_m_.end(), size_m);
  if (it == sizes_m_.begin()) return passing_below_;
  const std::size_t k = static_cast<std::size_t>(it - sizes_m_.begin()) - 1;  // sizes[k] <= d
  if (k + 1 == sizes_m_.size() || hold_[k]) return passing_[k];
  const double t = std::log(size_m / sizes_m_[k]) / std::log(sizes_m_[k + 1] / sizes_m_[k]);
  return passing_[k] + t * (passing_[k + 1] - passing_[k]);
}

double PsdCurve::sizeAtPassing(double fraction) const {
  if (sizes_m_.empty()) return 0.0;
  for (std::size_t k = 0; k < sizes_m_.size(); ++k) {
    if (passing_[k] < fraction) continue;
    if (k == 0) return sizes_m_.front();
    if (hold_[k - 1]) return sizes_m_[k];  // a step: the piece at d_k carries F across `fraction`
    const double df = passing_[k] - passing_[k - 1];
    const double t = df > 0.0 ? (fraction - passing_[k - 1]) / df : 1.0;
    return sizes_m_[k - 1] * std::pow(sizes_m_[k] / sizes_m_[k - 1], t);
  }
  return sizes_m_.back();  // F never reaches `fraction` (should not happen for a full PSD)
}

std::vector<double> logSpacedSizes(double lo_m, double hi_m, std::size_t n) {
  if (!(lo_m > 0.0) || !(hi_m >= lo_m) || n < 2) {
    throw std::invalid_argument("logSpacedSizes needs 0 < lo <= hi and n >= 2");
  }
  std::vector<double> out(n);
  const double step = std::log(hi_m / lo_m) / static_cast<double>(n - 1);
  for (std::size_t i = 0; i < n; ++i) out[i] = lo_m * std::exp(step * static_cast<double>(i));
  out.front() = lo_m;  // exact ends, so callers can rely on them
  out.back() = hi_m;
  return out;
}

}  // namespace rocksweep::results
