#pragma once
// Scene builders for the polyhedra-in-the-engine tests (issue 14 phase B): real rock, boxes and
// hulls as `particles[].shape` with `orientation`.
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

namespace rocksweep::test {

inline nlohmann::json polyRock(double e = 0.5, double mu = 0.5) {
  return {{"youngs_modulus_Pa", 52e9}, {"poisson_ratio", 0.25}, {"density_kg_m3", 2930.0}, {"restitution", e}, {"friction", mu}};
}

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
  s["materials"]["rock"] = polyRock(e, mu);
  s["particles"] = particles;
  s["numerics"] = {{"end_time_s", end_time_s}};
  return s;
}

}  // namespace rocksweep::test
