#pragma once
// Small sweep specs the CLI tests run.
#include <string>

namespace rocksweep::testing {

// A cheap free sweep: two spheres in head-on collision (no gravity, no ground), dt = 1 us, so a
// job costs about end_time_s / 1e-5 s of CPU. velocities x radii x replicates jobs (particle 0's
// speed 0.5, 0.75, ... m/s; particle 1's radius 0.01, 0.012, ... m).
struct TwoSphereGrid {
  int velocities = 4;
  int radii = 2;
  int replicates = 3;
  double end_time_s = 0.01;
};
std::string twoSphereSpec(const std::string& name, const TwoSphereGrid& grid = {});

}  // namespace rocksweep::testing
