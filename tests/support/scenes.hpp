#pragma once
// The test suite's one rock and small scenes: every test that needs the paper's rock, a sphere or
// box particle, a head-on pair, a polyhedral scene or the Table 2 breakage block builds it here.
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

namespace rocksweep::testing {

// The paper's rock (Table 1, limestone): E = 52 GPa, nu = 0.25, rho = 2930 kg/m^3.
inline constexpr double kRockYoungsModulus_Pa = 52e9;
inline constexpr double kRockPoissonRatio = 0.25;
inline constexpr double kRockDensity_kg_m3 = 2930.0;

// The rock as a scene material with `extra` keys added (restitution, friction, rolling_friction,
// ...); a key left out takes the scene schema's default.
inline nlohmann::json rockMaterial(const nlohmann::json& extra = nlohmann::json::object()) {
  nlohmann::json m = {
      {"youngs_modulus_Pa", kRockYoungsModulus_Pa}, {"poisson_ratio", kRockPoissonRatio}, {"density_kg_m3", kRockDensity_kg_m3}};
  m.update(extra);
  return m;
}

// The rock with restitution e and friction mu stated (the contact checks), optionally stiffer or softer.
inline nlohmann::json rock(double e = 0.5, double mu = 0.5, double E = kRockYoungsModulus_Pa) {
  return {{"youngs_modulus_Pa", E},
          {"poisson_ratio", kRockPoissonRatio},
          {"density_kg_m3", kRockDensity_kg_m3},
          {"restitution", e},
          {"friction", mu}};
}

// Steel of the drop-weight test (Table 1): E = 182 GPa, nu = 0.30, rho = 7800 kg/m^3, `extra` added.
inline constexpr double kSteelYoungsModulus_Pa = 182e9;
inline constexpr double kSteelPoissonRatio = 0.30;
inline nlohmann::json steelMaterial(const nlohmann::json& extra = nlohmann::json::object()) {
  nlohmann::json m = {
      {"youngs_modulus_Pa", kSteelYoungsModulus_Pa}, {"poisson_ratio", kSteelPoissonRatio}, {"density_kg_m3", 7800.0}};
  m.update(extra);
  return m;
}

// The paper's Table 2 breakage block (d_ref 5 mm, E_min,ref 100 J/kg, S 0.002 kg/J, A 47.5 %),
// with `extra` keys added or replaced.
inline nlohmann::json table2Breakage(const nlohmann::json& extra = nlohmann::json::object()) {
  nlohmann::json b = {{"d_ref_m", 0.005}, {"e_min_ref_J_kg", 100}, {"selection_S_kg_J", 0.002}, {"t10_max_pct", 47.5}};
  b.update(extra);
  return b;
}

inline nlohmann::json particle(double x, double y, double z, double r, double vx = 0, double vy = 0, double vz = 0) {
  return {{"position_m", {x, y, z}}, {"radius_m", r}, {"velocity_m_s", {vx, vy, vz}}};
}

// No gravity, no ground: a spinning 0.4 m sphere meets a 0.3 m one, their centres `offset_m`
// apart across the line of approach (0: nearly head-on), at 30 m/s relative.
inline nlohmann::json spinningPairScene(double offset_m) {
  nlohmann::json s;
  s["materials"]["rock"] = rock();
  s["ground"] = {{"type", "none"}};
  s["gravity_m_s2"] = 0.0;
  s["particles"] = {{{"position_m", {-0.2, 0.0, 0.0}},
                     {"radius_m", 0.2},
                     {"velocity_m_s", {20.0, 1.0, 0.0}},
                     {"angular_velocity_rad_s", {0.0, 0.0, 15.0}}},
                    {{"position_m", {0.1505, offset_m, 0.0}}, {"radius_m", 0.15}, {"velocity_m_s", {-10.0, 0.0, 0.0}}}};
  return s;
}

// Two equal spheres (radius r) touching at the origin, approaching head-on at relative speed v.
// dt_fraction 0.02: about 100-200 steps per contact (the analytic checks need a resolved contact).
inline nlohmann::json headOnScene(double e, double v, double r = 0.05, double E = kRockYoungsModulus_Pa,
                                  double dt_fraction = 0.02) {
  nlohmann::json s;
  s["materials"]["rock"] = rock(e, 0.5, E);
  s["ground"] = {{"type", "none"}};
  s["gravity_m_s2"] = 0.0;
  s["particles"] = {particle(-r, 0, 0, r, 0.5 * v), particle(r, 0, 0, r, -0.5 * v)};
  s["numerics"] = {{"end_time_s", 1.0}, {"dt_fraction", dt_fraction}};
  return s;
}

inline double sphereMass(double r, double rho = kRockDensity_kg_m3) { return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

// Hertz (elastic) contact duration and maximum overlap for reduced mass m, radius R, modulus E*.
inline double hertzDuration(double m, double R, double E, double v) {
  return 2.9432 * std::pow(15.0 * m / (16.0 * E * std::sqrt(R)), 0.4) * std::pow(v, -0.2);
}
inline double hertzMaxOverlap(double m, double R, double E, double v) {
  return std::pow(15.0 * m * v * v / (16.0 * E * std::sqrt(R)), 0.4);
}

// Polyhedra (issue 14 phase B): boxes and hulls as `particles[].shape` with `orientation`.
inline nlohmann::json quatJson(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

inline nlohmann::json boxParticle(const Eigen::Vector3d& size, const Eigen::Vector3d& centre,
                                  const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
  return {{"position_m", {centre.x(), centre.y(), centre.z()}},
          {"shape", {{"type", "box"}, {"size_m", {size.x(), size.y(), size.z()}}}},
          {"orientation", quatJson(q)}};
}

// A scene of particles on the ground plane (z = 0) under gravity, one material.
inline nlohmann::json polyScene(const nlohmann::json& particles, double end_time_s, double e = 0.5, double mu = 0.5) {
  nlohmann::json s;
  s["materials"]["rock"] = rock(e, mu);
  s["particles"] = particles;
  s["numerics"] = {{"end_time_s", end_time_s}};
  return s;
}

}  // namespace rocksweep::testing
