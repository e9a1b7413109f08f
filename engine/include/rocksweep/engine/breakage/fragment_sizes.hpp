#pragma once
// Sampling the volumes of the fragments of one breakage event from its progeny curve
// (mass-pool algorithm, docs/MODEL.md §5).
#include <cstddef>
#include <random>
#include <vector>

#include <rocksweep/engine/breakage/progeny_curve.hpp>

namespace rocksweep::engine::breakage {

// Mass below the smallest simulated size: not simulated as particles, kept with the size curve it
// came from so the PSD stays complete. Passing within the fines at ratio x (< cutoff_ratio) is
// curve.passing(x) / curve.passing(cutoff_ratio).
struct FinesRecord {
  double mass_kg = 0.0;
  double parent_diameter_m = 0.0;
  double t10_pct = 0.0;
  double cutoff_ratio = 0.0;  // largest fines size / parent diameter, in (0, 1]
};

struct SampledVolumes {
  std::vector<double> volumes_m3;   // fragments, largest first; each >= (pi/6) d_min^3
  double fines_volume_m3 = 0.0;     // sum(volumes) + fines = parent volume (up to rounding)
  double fines_cutoff_ratio = 0.0;  // see FinesRecord
  // Part of fines_volume_m3 that is not below d_min: the curve's mass left once
  // `max_fragments` fragments exist (its own cause of fines, never the curve's).
  double cap_volume_m3 = 0.0;
};

// Walks size classes from the parent size down to d_min (log-spaced, ~12 per decade, with the
// t_n knots as class edges). Each class adds its mass (from the curve) to a pool; fragment sizes
// are drawn from the class's number density (mass density / size^3, exact for the piecewise
// curve) and accepted while the pool holds at least `phase` x its volume, phase ~ U(0,1) drawn
// once per event (error diffusion with a random phase: unbiased over events, large chips possible).
// The pool's excess or debt passes to the next smaller class, so the cumulative fragment mass
// above any class edge stays within about one fragment of the curve. Mass below d_min and
// everything left once `max_fragments` fragments exist go to fines; mass below d_min is never
// borrowed. The last remainder above d_min (less than one smallest fragment) joins the smallest
// fragment, so resolved mass stays resolved; with no fragment at all it becomes one fragment of
// d_min with probability remainder / V(d_min) (else fines), unbiased over events.
// Deterministic for the same generator state.
// Requires parent_diameter_m > 0, d_min_m > 0, max_fragments >= 1.
SampledVolumes sampleFragmentVolumes(const ProgenyCurve& curve, double parent_diameter_m, double d_min_m,
                                     std::size_t max_fragments, std::mt19937_64& rng);

// A particle can break only if it can yield two fragments of at least d_min: d > 2^{1/3} d_min.
bool canBreak(double diameter_m, double d_min_m);

}  // namespace rocksweep::engine::breakage
