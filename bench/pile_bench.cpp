// Reference benchmark driver (bench/run_vs_liggghts.sh): monodisperse spheres (d = 0.1 m) from a
// lattice file falling onto the ground, Hertz-Mindlin with history, fixed dt, N steps, one core.
// Builds the scene in memory (no JSON) so that peak memory is the engine's own.
// usage: rocksweep_bench LATTICE.xyz soft|stiff STEPS [plain|breakage]
//   plain: rebuild on the classic "any particle moved > skin/2" rule only (as the peers do);
//   default: also skip rebuilds while the displacement box is smaller than the skin;
//   breakage: as the default, plus a breakage block no particle can ever use (E_min above all the
//   energy in the scene): measures what the breakage books cost when nothing can break
//   (bench/breakage_books.sh).
#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/engine/scene_config.hpp>
#include <rocksweep/engine/simulation.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numbers>
#include <string>

using namespace rocksweep::engine;

int main(int argc, char** argv) {
  if (argc != 4 && argc != 5) {
    std::cerr << "usage: rocksweep_bench LATTICE.xyz soft|stiff STEPS [plain|breakage]\n";
    return 2;
  }
  const std::string kind = argv[2];
  const bool soft = kind == "soft";
  if (!soft && kind != "stiff") {
    std::cerr << "kind is soft or stiff\n";
    return 2;
  }
  SceneConfig c;
  Material rock;
  rock.name = "rock";
  rock.youngs_modulus_Pa = rock.unscaled_youngs_modulus_Pa = soft ? 52e6 : 52e9;
  rock.poisson_ratio = 0.25;
  rock.density_kg_m3 = 2930.0;
  rock.friction = 0.5;
  rock.restitution = 0.5;
  c.materials = {rock};
  c.pairs.n = 1;
  c.pairs.table = {makePairCoefficients(rock, rock, 0.5, 0.5, 0.0)};
  c.numerics.dt_s = soft ? 4.064481e-04 : 1.285302e-05;  // 0.2 x Rayleigh, as for the peers
  c.numerics.max_steps = std::stoull(argv[3]);
  c.numerics.skin_fraction = 0.5;  // skin 0.025 m = d/4, rebuild at skin/2 displacement
  const std::string mode = argc == 5 ? argv[4] : "";
  if (!mode.empty() && mode != "plain" && mode != "breakage") {
    std::cerr << "the fourth argument is plain or breakage\n";
    return 2;
  }
  c.numerics.galilean_rebuild = mode != "plain";
  // E_min(0.1 m) = 1e8 x 0.005 / 0.1 = 5e6 J/kg: more than the whole pile's energy per grain mass.
  if (mode == "breakage")
    c.breakage = {{"d_ref_m", 0.005}, {"e_min_ref_J_kg", 1e8}, {"selection_S_kg_J", 0.002}, {"t10_max_pct", 47.5}};
  c.output_particles = false;
  std::ifstream in(argv[1]);
  double x, y, z, r;
  while (in >> x >> y >> z >> r) {
    ParticleInit p;
    p.position_m = Vec3(x, y, z);
    p.radius_m = r;
    p.mass_kg = rock.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    c.particles.push_back(p);
  }
  const std::size_t n = c.particles.size();
  if (n == 0) {
    std::cerr << "no particles read from " << argv[1] << "\n";
    return 2;
  }
  Simulation sim(std::move(c));
  const nlohmann::json no_scene = nlohmann::json::object();
  attachBreakageHook(sim, no_scene);
  sim.run();
  double ztop = 0.0;
  for (const auto& p : sim.particles().position()) ztop = std::max(ztop, p.z());
  const double pts = static_cast<double>(n) * static_cast<double>(sim.steps()) / sim.wallTime_s();
  std::printf(
      "rocksweep N=%zu steps=%llu loop_s=%.3f PTS/s=%.3g status=%s contacts=%zu rebuilds=%llu zmax=%.3f balance=%.2e "
      "breakage_active_steps=%llu\n",
      n, static_cast<unsigned long long>(sim.steps()), sim.wallTime_s(), pts, sim.failed() ? sim.failure().c_str() : "ok",
      sim.contactCount(), static_cast<unsigned long long>(sim.neighborBuilds()), ztop, sim.energy().balanceError(),
      static_cast<unsigned long long>(sim.breakageActiveSteps()));
  return sim.failed() ? 1 : 0;
}
