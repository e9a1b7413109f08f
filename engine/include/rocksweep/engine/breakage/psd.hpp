#pragma once
// Mass-passing particle size distribution of a block's fragments plus its fines.
#include <cstddef>
#include <vector>

#include <rocksweep/engine/breakage/fragment_sizes.hpp>
#include <rocksweep/engine/breakage/progeny_curve.hpp>

namespace rocksweep::engine::breakage {

struct PsdPoint {
  double size_m = 0.0;
  double passing = 0.0;  // mass fraction in [0, 1]
};

struct SizedMass {
  double diameter_m = 0.0;  // equivalent-sphere diameter
  double mass_kg = 0.0;
};

// The mass fraction passing any size: fragments at their equivalent diameter, each fines record
// spread below its cutoff with its own progeny curve.
class MassPassing {
 public:
  MassPassing(std::vector<SizedMass> fragments, std::vector<FinesRecord> fines, const TnFamily& family);
  double passing(double size_m) const;
  // Size at which passing reaches `fraction` (common::sizeAtPassing: the piece that carries the
  // cumulative mass across it, or inside the fines' progeny curves, searched in [min_size_m,
  // top_size_m]).
  double sizeAt(double fraction, double min_size_m, double top_size_m) const;

 private:
  double finesRecordPassingKg(std::size_t k, double size_m) const;  // of fines record k, finer than size_m
  double finesPassingKg(double size_m) const;                       // of all fines

  std::vector<SizedMass> fragments_;
  std::vector<FinesRecord> fines_;
  std::vector<ProgenyCurve> curves_;
  double total_kg_ = 0.0;
};

// Passing at `points` log-spaced sizes from `min_size_m` to `top_size_m` (the initial block
// size, where passing is 1 when every fragment is at most that size). Fragments count at their
// equivalent diameter; each fines record is spread below its cutoff with its own progeny curve.
// Total mass = fragments + fines. Requires 0 < min_size_m < top_size_m, points >= 2.
std::vector<PsdPoint> massPassingCurve(const std::vector<SizedMass>& fragments, const std::vector<FinesRecord>& fines,
                                       const TnFamily& family, double min_size_m, double top_size_m, int points);

}  // namespace rocksweep::engine::breakage
