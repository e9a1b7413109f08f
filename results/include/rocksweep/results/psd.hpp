#pragma once
#include <cstddef>
#include <vector>

namespace rocksweep::results {

// Mass-based cumulative particle size distribution F(d): the fraction of the block's mass held
// in pieces of size <= d. Sizes are equivalent-sphere diameters in metres (the engine's `psd`
// and `fragments[].diameter_m` use the same definition). Invariants: sizes strictly ascending
// and > 0; passing non-decreasing, within [0, 1]. Between points a curve either holds its value
// (a step: the exact distribution of a finite fragment list) or runs straight in (ln d, F) (a
// sampled curve, as drawn on a semi-log chart); a curve may mix both.
class PsdCurve {
 public:
  PsdCurve() = default;

  // Exact step CDF of a fragment list. Mass is normalised by the total (fragments + fines).
  // Fines (mass finer than the scene's minimum fragment size) are lumped at `fines_size_m`
  // (<= 0: at every size > 0). Diameters above `block_diameter_m` are clamped to it (round-off
  // of d = (6V/pi)^(1/3)). Throws std::invalid_argument on negative masses or zero total mass.
  static PsdCurve fromFragments(const std::vector<double>& diameters_m, const std::vector<double>& masses_kg,
                                double fines_mass_kg, double fines_size_m, double block_diameter_m);

  // Exact step CDF at and above `fines_size_m` (= d_min; all fines are finer), and below it the
  // sampled `below` curve (the engine's psd, which spreads the fines below d_min along their
  // progeny curves), joined linearly in ln d up to the exact value at d_min and capped by it.
  static PsdCurve fromFragmentsWithFinesShape(const std::vector<double>& diameters_m, const std::vector<double>& masses_kg,
                                              double fines_mass_kg, double fines_size_m, double block_diameter_m,
                                              const PsdCurve& below);

  // Sampled curve (the engine's `psd`): points sorted by size, duplicates merged, passing
  // clipped to [0, 1] and made non-decreasing; joined linearly in ln d. Throws
  // std::invalid_argument if empty.
  static PsdCurve fromSamples(std::vector<double> sizes_m, std::vector<double> passing);

  // F(d). Below the first point: passingBelow().
  double passingAt(double size_m) const;

  // Smallest size at which F reaches `fraction`: across a step, the size of the step (the piece
  // that carries the cumulative mass across it); across a sampled segment, interpolated linearly in
  // ln d (the grading-curve convention). Returns the first point's size when F already reaches
  // `fraction` there. A fragment list's d50 comes from common::sizeAtPassing, which this matches.
  double sizeAtPassing(double fraction) const;

  const std::vector<double>& sizes_m() const noexcept { return sizes_m_; }
  const std::vector<double>& passing() const noexcept { return passing_; }
  double passingBelow() const noexcept { return passing_below_; }
  // True when F jumps at point k (the segment from k-1 holds F[k-1] up to d[k]); false when the
  // segment is a straight line in ln d. For k = 0: F jumps from passingBelow().
  bool jumpsAt(std::size_t k) const { return k == 0 || hold_[k - 1]; }
  // True when every segment is a step (an exact fragment CDF).
  bool isStep() const;

 private:
  std::vector<double> sizes_m_;
  std::vector<double> passing_;
  std::vector<bool> hold_;      // per segment k -> k+1: true = step, false = log-linear
  double passing_below_ = 0.0;  // F for d < sizes_m_.front()
};

// n >= 2 sizes from lo_m to hi_m (both included), equally spaced in ln d. Requires 0 < lo <= hi.
std::vector<double> logSpacedSizes(double lo_m, double hi_m, std::size_t n);

}  // namespace rocksweep::results
