// Boxes against spheres in one run (docs/POLYHEDRA.md §11): a cubic lattice of N bodies resting on
// the ground and on each other under gravity (every body touching its neighbours: the costly
// case for polyhedra), real rock stiffness, fixed dt = 0.2 x Rayleigh of a 0.1 m sphere, the same
// number of steps for both. Spheres of d = 0.1 m touching; cubes of the same volume (edge
// d (pi/6)^(1/3)) face to face, each turned by a small random angle (no exactly aligned faces).
// The sphere pile runs the engine's sphere path (rocksweep vs LIGGGHTS on a sphere pile:
// bench/run_vs_liggghts.sh), so the ratio places a box pile against LIGGGHTS' sphere pile too.
// usage: rocksweep_box_pile_bench [N] [STEPS]   (defaults 10000, 100)
// Measured (engine 0.5.2, loaded 2-core VM, median of 3 runs of `1000 60`): boxes/spheres 148 in
// thread CPU time (111 wall); docs/POLYHEDRA.md §13.
#include <rocksweep/engine/scene_config.hpp>
#include <rocksweep/engine/simulation.hpp>

#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <string>

using namespace rocksweep::engine;

namespace {

// CPU time of this thread: steadier than wall time on a shared machine (the VM's 2 cores are
// often fully taken by other work; the wall time then measures the scheduler).
double threadCpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Timing {
  double seconds = 0.0;
  double cpu_s = 0.0;
  std::size_t contacts = 0;
  bool ok = false;
};

Timing runPile(bool boxes, std::size_t n, std::uint64_t steps) {
  SceneConfig c;
  Material rock;
  rock.name = "rock";
  rock.youngs_modulus_Pa = rock.unscaled_youngs_modulus_Pa = 52e9;
  rock.poisson_ratio = 0.25;
  rock.density_kg_m3 = 2930.0;
  rock.friction = 0.5;
  rock.restitution = 0.5;
  c.materials = {rock};
  c.pairs.n = 1;
  c.pairs.table = {makePairCoefficients(rock, rock, 0.5, 0.5, 0.0)};
  c.numerics.dt_s = 1.285302e-05;  // 0.2 x Rayleigh of a 0.1 m sphere (an equal-volume cube: the same)
  c.numerics.max_steps = steps;
  c.numerics.ballistic_flight = false;
  // The pile settles at a fixed dt above the polyhedra's Hertz share, so its books end short and
  // since engine 0.10.0 the ledger would stop the run after a few steps: this bench times steps.
  c.numerics.energy_tolerance = std::numeric_limits<double>::infinity();
  c.output_particles = false;
  const double d = 0.1, edge = d * std::cbrt(std::numbers::pi / 6.0);
  const double pitch = boxes ? edge : d;
  const auto side = static_cast<std::size_t>(std::ceil(std::cbrt(static_cast<double>(n) / 1.6)));
  const auto cube = std::make_shared<const shape::ConvexPolyhedron>(shape::ConvexPolyhedron::box(Vec3::Constant(edge)));
  std::mt19937_64 rng(1);
  std::normal_distribution<double> tilt(0.0, 0.01);  // rad
  for (std::size_t k = 0; c.particles.size() < n; ++k) {
    ParticleInit p;
    p.position_m = Vec3(pitch * static_cast<double>(k % side), pitch * static_cast<double>((k / side) % side),
                        0.5 * pitch + pitch * static_cast<double>(k / (side * side)));
    p.mass_kg = rock.density_kg_m3 * std::numbers::pi / 6.0 * d * d * d;
    p.radius_m = 0.5 * d;
    if (boxes) {
      p.polyhedron = cube;
      p.orientation = Quat(Eigen::AngleAxisd(tilt(rng), Vec3::UnitX()) * Eigen::AngleAxisd(tilt(rng), Vec3::UnitY()) *
                           Eigen::AngleAxisd(tilt(rng), Vec3::UnitZ()));
      p.position_m.z() += 0.5 * edge * 0.03;  // room for the tilt above the ground
    }
    c.particles.push_back(p);
  }
  Simulation sim(std::move(c));
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = threadCpu_s();
  sim.run();
  Timing t;
  t.cpu_s = threadCpu_s() - c0;
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t.contacts = sim.contactCount();
  t.ok = !sim.failed();
  if (sim.failed()) std::fprintf(stderr, "%s: %s\n", boxes ? "boxes" : "spheres", sim.failure().c_str());
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t n = argc > 1 ? std::stoul(argv[1]) : 10000;
  const std::uint64_t steps = argc > 2 ? std::stoull(argv[2]) : 100;
  const Timing s = runPile(false, n, steps);
  const Timing b = runPile(true, n, steps);
  const auto per = [&](const Timing& t) { return 1e6 * t.seconds / (static_cast<double>(n) * static_cast<double>(steps)); };
  std::printf(
      "N=%zu steps=%llu spheres: %.3f s (%.3g us per body-step, %zu contacts) boxes: %.3f s (%.3g us per body-step, %zu "
      "contacts) ratio boxes/spheres %.1f cpu: spheres %.3f s boxes %.3f s ratio %.1f status %s\n",
      n, static_cast<unsigned long long>(steps), s.seconds, per(s), s.contacts, b.seconds, per(b), b.contacts,
      b.seconds / s.seconds, s.cpu_s, b.cpu_s, b.cpu_s / s.cpu_s, s.ok && b.ok ? "ok" : "failed");
  return s.ok && b.ok ? 0 : 1;
}
