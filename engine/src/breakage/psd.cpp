#include <rocksweep/engine/breakage/psd.hpp>

#include <rocksweep/common/mass_median.hpp>

#include <algorithm>
#include <cmath>

namespace rocksweep::engine::breakage {

MassPassing::MassPassing(std::vector<SizedMass> fragments, std::vector<FinesRecord> fines, const TnFamily& family)
    : fragments_(std::move(fragments)), fines_(std::move(fines)) {
  for (const SizedMass& f : fragments_) total_kg_ += f.mass_kg;
  for (const FinesRecord& r : fines_) total_kg_ += r.mass_kg;
  curves_.reserve(fines_.size());
  for (const FinesRecord& r : fines_) curves_.emplace_back(r.t10_pct, family);
}

double MassPassing::finesRecordPassingKg(std::size_t k, double size_m) const {
  const FinesRecord& r = fines_[k];
  const double x = size_m / r.parent_diameter_m;
  if (x >= r.cutoff_ratio) return r.mass_kg;
  const double at_cut = curves_[k].passing(r.cutoff_ratio);
  return at_cut > 0.0 ? r.mass_kg * curves_[k].passing(x) / at_cut : 0.0;
}

double MassPassing::finesPassingKg(double size_m) const {
  double passing = 0.0;
  for (std::size_t k = 0; k < fines_.size(); ++k) passing += finesRecordPassingKg(k, size_m);
  return passing;
}

double MassPassing::passing(double size_m) const {
  double passing = 0.0;
  for (const SizedMass& f : fragments_)
    if (f.diameter_m <= size_m * (1.0 + 1e-12)) passing += f.mass_kg;
  for (std::size_t k = 0; k < fines_.size(); ++k) passing += finesRecordPassingKg(k, size_m);
  return total_kg_ > 0.0 ? std::clamp(passing / total_kg_, 0.0, 1.0) : 0.0;
}

double MassPassing::sizeAt(double fraction, double min_size_m, double top_size_m) const {
  if (!(total_kg_ > 0.0)) return min_size_m;
  double fines_kg = 0.0;
  for (const FinesRecord& r : fines_) fines_kg += r.mass_kg;
  std::vector<common::Piece> pieces;
  pieces.reserve(fragments_.size());
  for (const SizedMass& f : fragments_) pieces.push_back({f.diameter_m, f.mass_kg});
  // Inside the fines: bisection in ln(size) on their own progeny curves (60 halvings reach double
  // precision).
  const auto in_fines = [&](double share) {
    const double want_kg = share * fines_kg;
    if (finesPassingKg(min_size_m) >= want_kg) return min_size_m;
    double lo = std::log(min_size_m), hi = std::log(top_size_m);
    if (finesPassingKg(top_size_m) < want_kg) return top_size_m;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (finesPassingKg(std::exp(mid)) >= want_kg ? hi : lo) = mid;
    }
    return std::exp(hi);
  };
  return std::min(top_size_m, common::sizeAtPassing(std::move(pieces), fines_kg, fraction, in_fines));
}

std::vector<PsdPoint> massPassingCurve(const std::vector<SizedMass>& fragments, const std::vector<FinesRecord>& fines,
                                       const TnFamily& family, double min_size_m, double top_size_m, int points) {
  const MassPassing curve(fragments, fines, family);
  std::vector<PsdPoint> out;
  for (int i = 0; i < points; ++i) {
    const double s = min_size_m * std::pow(top_size_m / min_size_m, static_cast<double>(i) / (points - 1));
    out.push_back({s, curve.passing(s)});
  }
  return out;
}

}  // namespace rocksweep::engine::breakage
