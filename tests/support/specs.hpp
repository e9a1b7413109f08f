#pragma once
// Small sweep specs the CLI tests run.
#include <string>

namespace rocksweep::testing {

// A cheap free sweep: two spheres in head-on collision (no gravity, no ground), dt = 1 us.
// velocities x radii x replicates jobs (particle 0's speed 0.5, 0.75, ... m/s; particle 1's radius
// 0.01, 0.012, ... m). After the collision the engine jumps the free flight (ballistic_flight), so a
// job costs about a millisecond whatever end_time_s; tests that must interrupt a run mid-way turn
// the jump off, and a job then steps all of end_time_s (about 40 ns a step: 40 ms per simulated s).
struct TwoSphereGrid {
  int velocities = 4;
  int radii = 2;
  int replicates = 3;
  double end_time_s = 0.01;
  bool ballistic_flight = true;
};
std::string twoSphereSpec(const std::string& name, const TwoSphereGrid& grid = {});

}  // namespace rocksweep::testing
