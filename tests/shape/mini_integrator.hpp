#pragma once
// Test-only integrator for a few polyhedra (not the engine): velocity Verlet for the centre of
// mass, angular-momentum half kicks around the free-rotation splitting, gravity, a half-space
// ground, all pairs tested every step. It drives the shape kernels through the dynamic checks of
// issue 14 before phase B wires them into the Simulation.
#include <cstddef>
#include <map>
#include <utility>
#include <vector>

#include <rocksweep/engine/material.hpp>
#include <rocksweep/engine/shape/convex_polyhedron.hpp>
#include <rocksweep/engine/shape/narrow_phase.hpp>
#include <rocksweep/engine/shape/polyhedral_contact_law.hpp>

namespace rocksweep::test {

using engine::shape::Plane;
using engine::shape::Quat;
using engine::shape::Vec3;

struct MiniBody {
  const engine::shape::ConvexPolyhedron* shape = nullptr;
  Vec3 x = Vec3::Zero(), v = Vec3::Zero();
  Quat q = Quat::Identity();
  Vec3 angular_momentum = Vec3::Zero();  // world
  double mass = 0.0;
  Vec3 inertia = Vec3::Zero();  // principal, kg m^2
  Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
  Vec3 omega() const;
  engine::shape::BodyState state() const;
};

struct ContactRecord {
  bool active = false;
  Vec3 spring = Vec3::Zero();
  engine::shape::SeparationCache cache;
  double elastic_J = 0.0, spring_J = 0.0;
};

class MiniWorld {
 public:
  MiniWorld(const engine::PairCoefficients& pair, const engine::PairCoefficients& ground_pair, const Plane& ground,
            double gravity_m_s2, double dt_s);
  std::size_t add(const engine::shape::ConvexPolyhedron& shape, double density, const Vec3& x, const Quat& q,
                  const Vec3& v = Vec3::Zero(), const Vec3& omega = Vec3::Zero());
  void step();
  MiniBody& body(std::size_t i) { return bodies_[i]; }
  const MiniBody& body(std::size_t i) const { return bodies_[i]; }
  double time() const { return t_; }
  bool groundContact(std::size_t i) const { return ground_[i].active; }
  // Kinetic + gravitational (height above the origin) + elastic and spring energy in contacts.
  double totalEnergy() const;

 private:
  void computeForces();
  engine::shape::PolyhedralHertzLaw law_, ground_law_;
  Plane plane_;
  double g_, dt_, t_ = 0.0;
  bool forces_ready_ = false;
  std::vector<MiniBody> bodies_;
  std::vector<engine::shape::WorldPolyhedron> world_;
  std::vector<ContactRecord> ground_;
  std::map<std::pair<std::size_t, std::size_t>, ContactRecord> pairs_;
  engine::shape::NarrowPhase np_;
};

}  // namespace rocksweep::test
