#include "mini_integrator.hpp"

#include <limits>

#include <rocksweep/engine/shape/rigid_rotation.hpp>

namespace rocksweep::test {

using namespace engine::shape;

Vec3 MiniBody::omega() const { return angularVelocity(q, angular_momentum, inertia.cwiseInverse()); }

BodyState MiniBody::state() const {
  BodyState s;
  s.centre_m = x;
  s.velocity_m_s = v;
  s.angular_velocity_rad_s = omega();
  s.inv_mass_1_kg = 1.0 / mass;
  s.inv_inertia_world = inverseInertiaWorld(q, inertia.cwiseInverse());
  return s;
}

MiniWorld::MiniWorld(const engine::PairCoefficients& pair, const engine::PairCoefficients& ground_pair, const Plane& ground,
                     double gravity_m_s2, double dt_s)
    : law_(pair), ground_law_(ground_pair), plane_(ground), g_(gravity_m_s2), dt_(dt_s) {}

std::size_t MiniWorld::add(const ConvexPolyhedron& shape, double density, const Vec3& x, const Quat& q, const Vec3& v,
                           const Vec3& omega) {
  MiniBody b;
  b.shape = &shape;
  b.x = x, b.v = v, b.q = q;
  b.mass = density * shape.volume_m3();
  b.inertia = density * shape.principalInertiaPerDensity_m5();
  b.angular_momentum = q * b.inertia.cwiseProduct(q.conjugate() * omega);
  bodies_.push_back(b);
  world_.emplace_back();
  ground_.emplace_back();
  forces_ready_ = false;
  return bodies_.size() - 1;
}

void MiniWorld::computeForces() {
  const double inf = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    MiniBody& b = bodies_[i];
    b.force = Vec3(0.0, 0.0, -b.mass * g_);
    b.torque.setZero();
    world_[i].set(*b.shape, b.x, b.q);
  }
  BodyState ground_state;  // at rest, infinite mass
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    MiniBody& b = bodies_[i];
    ContactRecord& rec = ground_[i];
    const ContactGeometry g = np_.polyhedronHalfSpace(world_[i], plane_);
    if (!g.touching) {
      rec = ContactRecord{};
      continue;
    }
    // A is the body, B the ground: the force on the body is minus the force on B.
    const double r_star = PolyhedralHertzLaw::equivalentRadius(b.shape->equivalentRadius_m(), inf);
    const ContactResponse c =
        ground_law_.respond(g, r_star, b.state(), ground_state, rec.active ? rec.spring : Vec3::Zero(), dt_, true);
    b.force -= c.force_on_b_N;
    b.torque += c.torque_on_a_N_m;
    rec.active = true;
    rec.spring = c.spring_m;
    rec.elastic_J = c.elastic_energy_J;
    rec.spring_J = c.spring_energy_J;
  }
  for (std::size_t i = 0; i < bodies_.size(); ++i)
    for (std::size_t j = i + 1; j < bodies_.size(); ++j) {
      ContactRecord& rec = pairs_[{i, j}];
      const ContactGeometry g = np_.polyhedronPolyhedron(world_[i], world_[j], rec.cache);
      if (!g.touching) {
        const auto cache = rec.cache;
        rec = ContactRecord{};
        rec.cache = cache;
        continue;
      }
      MiniBody &a = bodies_[i], &b = bodies_[j];
      const double r_star = PolyhedralHertzLaw::equivalentRadius(a.shape->equivalentRadius_m(), b.shape->equivalentRadius_m());
      const ContactResponse c = law_.respond(g, r_star, a.state(), b.state(), rec.active ? rec.spring : Vec3::Zero(), dt_, true);
      b.force += c.force_on_b_N;
      a.force -= c.force_on_b_N;
      a.torque += c.torque_on_a_N_m;
      b.torque += c.torque_on_b_N_m;
      rec.active = true;
      rec.spring = c.spring_m;
      rec.elastic_J = c.elastic_energy_J;
      rec.spring_J = c.spring_energy_J;
    }
  forces_ready_ = true;
}

void MiniWorld::step() {
  if (!forces_ready_) computeForces();
  const double h = 0.5 * dt_;
  for (MiniBody& b : bodies_) {
    b.v += h / b.mass * b.force;
    b.angular_momentum += h * b.torque;
    b.x += dt_ * b.v;
    freeRotation(b.q, b.angular_momentum, b.inertia, dt_);
  }
  computeForces();  // damping and friction see the half-step velocities
  for (MiniBody& b : bodies_) {
    b.v += h / b.mass * b.force;
    b.angular_momentum += h * b.torque;
  }
  t_ += dt_;
}

double MiniWorld::totalEnergy() const {
  double e = 0.0;
  for (const MiniBody& b : bodies_)
    e += 0.5 * b.mass * b.v.squaredNorm() + rotationalEnergy(b.q, b.angular_momentum, b.inertia.cwiseInverse()) +
         b.mass * g_ * b.x.z();
  for (const ContactRecord& r : ground_) e += r.elastic_J + r.spring_J;
  for (const auto& [key, r] : pairs_) e += r.elastic_J + r.spring_J;
  return e;
}

}  // namespace rocksweep::test
