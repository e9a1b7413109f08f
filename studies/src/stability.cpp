#include <rocksweep/studies/stability.hpp>

#include <rocksweep/common/scene_facts.hpp>
#include <rocksweep/engine/scene_defaults.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <thread>

#include <rocksweep/studies/report_files.hpp>
#include <rocksweep/studies/run_metrics.hpp>

namespace rocksweep::studies {

namespace {

using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();

// A value the result writer may leave null (an unbounded time step, no end time) counts as +inf.
double numberOr(const json& j, const char* key, double fallback) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return fallback;
  return it->get<double>();
}

bool finiteNumber(const json& v) { return v.is_number() && std::isfinite(v.get<double>()); }

// Every number of the energy ledger, the time step, the particle list and the fragments.
std::string firstNonFinite(const json& r) {
  for (const auto& [k, v] : r.at("energy").items()) {
    if (v.is_object()) {
      for (const auto& [k2, v2] : v.items())
        if (!finiteNumber(v2)) return "energy." + k + "." + k2;
    } else if (!finiteNumber(v)) {
      return "energy." + k;
    }
  }
  for (const char* k : {"dt_s", "simulated_time_s", "max_overlap_fraction"}) {
    if (!finiteNumber(r.at("numerics").at(k))) return std::string("numerics.") + k;
  }
  const json& ps = r.at("particles");
  for (std::size_t i = 0; i < ps.size(); ++i) {
    for (const char* k : {"position_m", "velocity_m_s", "angular_velocity_rad_s"}) {
      for (const auto& x : ps[i].at(k)) {
        if (!finiteNumber(x)) return "particles[" + std::to_string(i) + "]." + k;
      }
    }
    for (const char* k : {"radius_m", "mass_kg"}) {
      if (!finiteNumber(ps[i].at(k))) return "particles[" + std::to_string(i) + "]." + k;
    }
  }
  if (r.contains("fragments")) {
    for (std::size_t i = 0; i < r.at("fragments").size(); ++i) {
      // Numbers and vectors of numbers; the launch and shape keys (issue 29) add text, flags and
      // nulls (an angle a fragment at rest does not have).
      for (const auto& [k, v] : r.at("fragments")[i].items()) {
        if (v.is_number() && !finiteNumber(v)) return "fragments[" + std::to_string(i) + "]." + k;
        if (v.is_array())
          for (const auto& x : v)
            if (!finiteNumber(x)) return "fragments[" + std::to_string(i) + "]." + k;
      }
    }
  }
  return {};
}

double densityOf(const json& scene, const json& particle) {
  const json& mats = scene.at("materials");
  const std::string name = particle.value("material", mats.begin().key());
  return mats.at(name).at("density_kg_m3").get<double>();
}

double initialMass(const json& scene, const json& r) {
  if (r.contains("rockfall")) return r.at("rockfall").at("block_mass_kg").get<double>();
  double m = 0.0;
  for (const auto& p : scene.at("particles")) {
    const double rad = p.at("radius_m").get<double>();
    m += 4.0 / 3.0 * std::numbers::pi * rad * rad * rad * densityOf(scene, p);
  }
  return m;
}

std::string fmt(double v) { return sig(v, 4); }

void add(StabilityOutcome& o, std::string name, bool passed, std::string detail) {
  o.criteria.push_back({std::move(name), passed, std::move(detail)});
}

// The result as bytes, minus the wall-clock fields that legitimately differ between runs.
std::string comparableBytes(json r) {
  if (r.contains("numerics")) r["numerics"].erase("wall_time_s");
  return r.dump();
}

json prepared(const StabilityCase& c) {
  json scene = c.scene;
  scene["output"]["particles"] = true;
  return scene;
}

}  // namespace

StabilityOutcome checkStabilityResult(const StabilityCase& c, const json& scene, const json& r) {
  StabilityOutcome o;
  o.name = c.name;
  o.status = r.value("status", "missing");
  const json& num = r.at("numerics");
  o.dt_s = numberOr(num, "dt_s", std::nan(""));
  o.steps = numberOr(num, "steps", 0.0);
  o.wall_time_s = numberOr(num, "wall_time_s", 0.0);
  o.max_overlap_fraction = numberOr(num, "max_overlap_fraction", std::nan(""));
  o.energy_error = std::abs(numberOr(r.at("energy"), "balance_error", std::nan("")));
  o.energy_tolerance = engine::numericsDefault<double>("energy_tolerance");
  if (scene.contains("numerics")) o.energy_tolerance = scene["numerics"].value("energy_tolerance", o.energy_tolerance);
  o.n_fragments = r.contains("n_fragments") ? r.at("n_fragments").get<double>() : static_cast<double>(r.value("n_particles", 0));

  add(o, "status_ok", o.status == "ok", o.status == "ok" ? "ok" : r.value("failure", o.status));
  const std::string bad = firstNonFinite(r);
  add(o, "finite", bad.empty(), bad.empty() ? "all finite" : "non-finite " + bad);
  add(o, "energy_ledger", o.energy_error <= o.energy_tolerance,
      "|balance error| " + fmt(o.energy_error) + " <= " + fmt(o.energy_tolerance));

  const json& ps = r.at("particles");
  double m_end = r.value("fines_mass_kg", 0.0);
  for (const auto& p : ps) m_end += p.at("mass_kg").get<double>();
  const double m0 = initialMass(scene, r);
  o.mass_error = std::abs(m_end - m0) / m0;
  add(o, "mass", o.mass_error <= kMassTolerance, "relative " + fmt(o.mass_error) + " <= " + fmt(kMassTolerance));

  const json ground = scene.value("ground", json::object());
  const bool has_ground = ground.value("type", engine::sceneDefault<std::string>("/properties/ground/properties/type")) != "none";
  const double z_ground = ground.value("z_m", engine::sceneDefault<double>("/properties/ground/properties/z_m"));
  const double g = scene.value("gravity_m_s2", common::defaultGravity_m_s2());
  if (has_ground) {
    double worst = 0.0;
    bool centre_below = false;
    for (const auto& p : ps) {
      const double z = p.at("position_m")[2].get<double>(), rad = p.at("radius_m").get<double>();
      centre_below = centre_below || z <= z_ground;
      worst = std::max(worst, (z_ground - (z - rad)) / rad);
    }
    add(o, "ground", !centre_below && worst <= kGroundPenetrationLimit,
        std::string(centre_below ? "a centre below the plane; " : "") + "max penetration/radius " + fmt(worst) +
            " <= " + fmt(kGroundPenetrationLimit));
  }

  // Physical speed bound: no particle may hold more energy than the whole system started with.
  const double e0 = r.at("energy").at("initial_J").get<double>();
  double worst_ratio = 0.0;
  for (const auto& p : ps) {
    const auto& v = p.at("velocity_m_s");
    const double v2 = v[0].get<double>() * v[0].get<double>() + v[1].get<double>() * v[1].get<double>() +
                      v[2].get<double>() * v[2].get<double>();
    const double m = p.at("mass_kg").get<double>();
    const double e = 0.5 * m * v2 + m * g * (p.at("position_m")[2].get<double>() - (has_ground ? z_ground : 0.0));
    worst_ratio = std::max(worst_ratio, e / e0);
  }
  add(o, "speed_energy_bound", worst_ratio <= 1.0 + o.energy_tolerance,
      "max particle (KE + PE) / E_0 " + fmt(worst_ratio) + " <= 1 + " + fmt(o.energy_tolerance));
  if (c.single_body_drop && r.contains("rockfall") && ps.size() == 1) {
    const json& rf = r.at("rockfall");
    const double v_imp = rf.at("impact_speed_m_s").get<double>();
    const double z0 = rf.at("bed_top_z_m").get<double>() + 0.5 * rf.at("block_diameter_m").get<double>();
    const auto& v = ps[0].at("velocity_m_s");
    const double speed = std::hypot(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
    const double z = ps[0].at("position_m")[2].get<double>();
    const double limit = std::sqrt(v_imp * v_imp + 2.0 * g * std::max(0.0, z0 - z)) * (1.0 + kSpeedTolerance);
    add(o, "speed_drop_bound", speed <= limit, "speed " + fmt(speed) + " <= " + fmt(limit) + " m/s");
    if (c.expected_restitution > 0.0) {
      const double e_app = std::sqrt(std::max(0.0, speed * speed + 2.0 * g * (z - z0))) / v_imp;
      const bool high_ok = e_app <= c.expected_restitution + kRestitutionSlack;
      const bool low_ok = c.expected_restitution < 0.5 || e_app >= c.expected_restitution - kRestitutionSlack;
      add(o, "restitution", high_ok && low_ok,
          "apparent e " + fmt(e_app) + " vs " + fmt(c.expected_restitution) + " +- " + fmt(kRestitutionSlack));
    }
  }

  // dt against both bounds the engine reports for the final state.
  const double rayleigh = numberOr(num, "dt_rayleigh_s", kInf), hertz = numberOr(num, "dt_hertz_s", kInf);
  const bool fixed = num.value("dt_fixed", false);
  const double frac = fixed ? 1.0 : numberOr(num, "dt_fraction", 1.0);
  const double dt_limit = frac * std::min(rayleigh, hertz);
  add(o, "dt_bounds", o.dt_s > 0.0 && o.dt_s <= dt_limit * (1.0 + 1e-9),
      "dt " + fmt(o.dt_s) + " <= " + fmt(frac) + " x min(Rayleigh " + fmt(rayleigh) + ", Hertz " + fmt(hertz) + ")");

  const double events = r.value("breakage_events", 0.0);
  if (c.expect_breakage) {
    add(o, "regime_breakage", events >= 1.0, fmt(events) + " breakage events >= 1");
  } else {
    add(o, "regime_no_breakage", events == 0.0 && ps.size() == 1,
        fmt(events) + " breakage events, " + std::to_string(ps.size()) + " particles (want 0, 1)");
  }
  if (c.min_fragments > 0) {
    add(o, "regime_fragments", o.n_fragments >= static_cast<double>(c.min_fragments),
        fmt(o.n_fragments) + " fragments >= " + std::to_string(c.min_fragments));
  }
  return o;
}

StabilityOutcome runStabilityCase(const StabilityCase& c) {
  const json scene = prepared(c);
  const TimedRun alone = runTimed(scene);
  StabilityOutcome o = checkStabilityResult(c, scene, alone.result);
  o.wall_time_s = alone.wall_time_s;
  o.cpu_time_s = alone.cpu_time_s;
  // The same scene twice at once on two threads: shared state or thread-dependent order would show.
  json a, b;
  {
    std::jthread t1([&] { a = runTimed(scene).result; });
    std::jthread t2([&] { b = runTimed(scene).result; });
  }
  const std::string ref = comparableBytes(alone.result);
  const bool same = comparableBytes(a) == ref && comparableBytes(b) == ref;
  add(o, "thread_independent", same, same ? "1 thread and 2 concurrent threads byte-identical" : "results differ");
  o.passed = true;
  for (const CriterionResult& k : o.criteria) {
    if (k.passed) continue;
    o.passed = false;
    if (!o.failed_criteria.empty()) o.failed_criteria += ';';
    o.failed_criteria += k.name;
  }
  return o;
}

std::string writeStabilityReport(const std::vector<StabilityOutcome>& outcomes, bool quick, const std::filesystem::path& dir) {
  std::string csv = csvRow({"case", "status", "dt_s", "steps", "wall_time_s", "cpu_time_s", "max_overlap_fraction",
                            "energy_error", "energy_tolerance", "mass_error", "n_fragments", "pass", "failed_criteria"});
  std::ostringstream md;
  md << "| case | dt s | steps | wall s | CPU s | max overlap / radius | energy error | mass error | fragments | result |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  std::ostringstream details;
  for (const StabilityOutcome& o : outcomes) {
    csv += csvRow({o.name, o.status, num(o.dt_s), num(o.steps), num(o.wall_time_s), num(o.cpu_time_s),
                   num(o.max_overlap_fraction), num(o.energy_error), num(o.energy_tolerance), num(o.mass_error),
                   num(o.n_fragments), o.passed ? "pass" : "fail", o.failed_criteria});
    md << "| " << o.name << " | " << sig(o.dt_s) << " | " << sig(o.steps, 6) << " | " << sig(o.wall_time_s) << " | "
       << sig(o.cpu_time_s) << " | " << sig(o.max_overlap_fraction) << " | " << sig(o.energy_error, 2) << " | "
       << sig(o.mass_error, 2) << " | " << sig(o.n_fragments, 6) << " | " << (o.passed ? "pass" : "FAIL: " + o.failed_criteria)
       << " |\n";
    details << "\n### " << o.name << "\n\n";
    for (const CriterionResult& k : o.criteria) {
      details << "- " << (k.passed ? "pass" : "FAIL") << " " << k.name << ": " << k.detail << "\n";
    }
  }
  const std::string table = md.str();
  std::ostringstream doc;
  doc << "# Stability suite (" << (quick ? "quick" : "full") << ")\n\n"
      << "Criteria: engine status ok; no NaN/Inf in energy, time step, particles, fragments; |energy balance "
         "error| <= the scene's numerics.energy_tolerance (default 0.01); relative mass error (particles + fines) "
         "<= "
      << num(kMassTolerance) << "; no centre below the ground and end penetration/radius <= " << num(kGroundPenetrationLimit)
      << "; every particle's KE + PE <= E_0 (1 + energy tolerance), and for a "
         "single unbroken drop speed <= sqrt(v_imp^2 + 2 g (z_0 - z)) (1 + "
      << num(kSpeedTolerance)
      << "); dt <= dt_fraction x min(Rayleigh, Hertz); result bytes identical on 1 thread and on 2 concurrent "
         "threads; the case's regime (breakage happened or not, fragment count).\n\n"
      << table << "\n## Criteria per case\n"
      << details.str();
  writeTextFile(dir / "stability.csv", csv);
  writeTextFile(dir / "stability.md", doc.str());
  return table;
}

}  // namespace rocksweep::studies
