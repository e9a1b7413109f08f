#pragma once
// Small scene builders shared by the engine tests.
#include <cmath>
#include <numbers>

#include <nlohmann/json.hpp>

namespace rocksweep::test {

inline nlohmann::json rock(double e = 0.5, double mu = 0.5, double E = 52e9) {
  return {{"youngs_modulus_Pa", E}, {"poisson_ratio", 0.25}, {"density_kg_m3", 2930.0}, {"restitution", e}, {"friction", mu}};
}

inline nlohmann::json particle(double x, double y, double z, double r, double vx = 0, double vy = 0, double vz = 0) {
  return {{"position_m", {x, y, z}}, {"radius_m", r}, {"velocity_m_s", {vx, vy, vz}}};
}

// Two equal spheres (radius r) touching at the origin, approaching head-on at relative speed v.
// dt_fraction 0.02: about 100-200 steps per contact (the analytic checks need a resolved contact).
inline nlohmann::json headOnScene(double e, double v, double r = 0.05, double E = 52e9, double dt_fraction = 0.02) {
  nlohmann::json s;
  s["materials"]["rock"] = rock(e, 0.5, E);
  s["ground"] = {{"type", "none"}};
  s["gravity_m_s2"] = 0.0;
  s["particles"] = {particle(-r, 0, 0, r, 0.5 * v), particle(r, 0, 0, r, -0.5 * v)};
  s["numerics"] = {{"end_time_s", 1.0}, {"dt_fraction", dt_fraction}};
  return s;
}

inline double sphereMass(double r, double rho = 2930.0) { return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

// Hertz (elastic) contact duration and maximum overlap for reduced mass m, radius R, modulus E*.
inline double hertzDuration(double m, double R, double E, double v) {
  return 2.9432 * std::pow(15.0 * m / (16.0 * E * std::sqrt(R)), 0.4) * std::pow(v, -0.2);
}
inline double hertzMaxOverlap(double m, double R, double E, double v) {
  return std::pow(15.0 * m * v * v / (16.0 * E * std::sqrt(R)), 0.4);
}

}  // namespace rocksweep::test
