#include <rocksweep/engine/breakage/psd.hpp>

#include <algorithm>
#include <cmath>

namespace rocksweep::engine::breakage {

std::vector<PsdPoint> massPassingCurve(const std::vector<SizedMass>& fragments, const std::vector<FinesRecord>& fines,
                                       const TnFamily& family, double min_size_m, double top_size_m, int points) {
  double total = 0.0;
  for (const SizedMass& f : fragments) total += f.mass_kg;
  for (const FinesRecord& r : fines) total += r.mass_kg;
  std::vector<ProgenyCurve> curves;
  curves.reserve(fines.size());
  for (const FinesRecord& r : fines) curves.emplace_back(r.t10_pct, family);
  std::vector<PsdPoint> out;
  for (int i = 0; i < points; ++i) {
    const double s = min_size_m * std::pow(top_size_m / min_size_m, static_cast<double>(i) / (points - 1));
    double passing = 0.0;
    for (const SizedMass& f : fragments)
      if (f.diameter_m <= s * (1.0 + 1e-12)) passing += f.mass_kg;
    for (std::size_t k = 0; k < fines.size(); ++k) {
      const FinesRecord& r = fines[k];
      const double x = s / r.parent_diameter_m;
      if (x >= r.cutoff_ratio) {
        passing += r.mass_kg;
      } else {
        const double at_cut = curves[k].passing(r.cutoff_ratio);
        passing += at_cut > 0.0 ? r.mass_kg * curves[k].passing(x) / at_cut : 0.0;
      }
    }
    out.push_back({s, total > 0.0 ? std::clamp(passing / total, 0.0, 1.0) : 0.0});
  }
  return out;
}

}  // namespace rocksweep::engine::breakage
