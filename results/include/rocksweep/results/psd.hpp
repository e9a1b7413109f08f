#pragma once
#include <cstddef>
#include <vector>

namespace rocksweep::results {

// Mass-based cumulative particle size distribution F(d): the fraction of the block's mass held
// in pieces of size <= d. Sizes are equivalent-sphere diameters in metres (the engine's `psd`
// and `fragments[].diameter_m` use the same definition). Invariants: sizes strictly ascending
// and > 0; passing non-decreasing, within [0, 1].
class PsdCurve {
 public:
  // kStep: the exact distribution of a finite fragment list (F jumps at every fragment size).
  // kLogLinear: sampled points joined by straight lines in (ln d, F), as on a semi-log chart.
  enum class Shape { kStep, kLogLinear };

  PsdCurve() = default;

  // Exact step CDF of a fragment list. Mass is normalised by the total (fragments + fines).
  // Fines (mass finer than the scene's minimum fragment size) are lumped at `fines_size_m`
  // (<= 0: at every size > 0). Diameters above `block_diameter_m` are clamped to it (round-off
  // of d = (6V/pi)^(1/3)). Throws std::invalid_argument on negative masses or zero total mass.
  static PsdCurve fromFragments(const std::vector<double>& diameters_m,
                                const std::vector<double>& masses_kg, double fines_mass_kg,
                                double fines_size_m, double block_diameter_m);

  // Sampled curve (the engine's `psd`): points sorted by size, duplicates merged, passing
  // clipped to [0, 1] and made non-decreasing. Throws std::invalid_argument if empty.
  static PsdCurve fromSamples(std::vector<double> sizes_m, std::vector<double> passing);

  // F(d). Below the first point: `passing_below` (step) or the first value (log-linear).
  double passingAt(double size_m) const;

  // Size at which F reaches `fraction` (d50 = sizeAtPassing(0.5)), interpolated linearly in
  // ln d between the curve's points (the grading-curve convention). Returns the first point's
  // size when F already reaches `fraction` there.
  double sizeAtPassing(double fraction) const;

  Shape shape() const noexcept { return shape_; }
  const std::vector<double>& sizes_m() const noexcept { return sizes_m_; }
  const std::vector<double>& passing() const noexcept { return passing_; }
  double passingBelow() const noexcept { return passing_below_; }

 private:
  Shape shape_ = Shape::kLogLinear;
  std::vector<double> sizes_m_;
  std::vector<double> passing_;
  double passing_below_ = 0.0;  // step curves: F for d < sizes_m_.front()
};

// n >= 2 sizes from lo_m to hi_m (both included), equally spaced in ln d. Requires 0 < lo <= hi.
std::vector<double> logSpacedSizes(double lo_m, double hi_m, std::size_t n);

}  // namespace rocksweep::results
