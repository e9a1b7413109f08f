// Free rigid-body rotation by the symmetric splitting (Dzhanibekov flip, symmetric-top precession).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include <rocksweep/engine/shape/convex_polyhedron.hpp>
#include <rocksweep/engine/shape/rigid_rotation.hpp>

using namespace rocksweep::engine::shape;

namespace {
// Reference: Euler's equations for the body-frame omega by classical RK4 (an independent method).
Vec3 eulerRhs(const Vec3& w, const Vec3& i) {
  return Vec3((i.y() - i.z()) * w.y() * w.z() / i.x(), (i.z() - i.x()) * w.z() * w.x() / i.y(),
              (i.x() - i.y()) * w.x() * w.y() / i.z());
}
std::vector<double> referenceFlips(Vec3 w, const Vec3& i, double dt, double t_end) {
  std::vector<double> flips;
  for (double t = 0.0; t < t_end; t += dt) {
    const Vec3 k1 = eulerRhs(w, i), k2 = eulerRhs(w + 0.5 * dt * k1, i);
    const Vec3 k3 = eulerRhs(w + 0.5 * dt * k2, i), k4 = eulerRhs(w + dt * k3, i);
    const Vec3 next = w + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    if ((next.y() > 0.0) != (w.y() > 0.0)) flips.push_back(t + dt * w.y() / (w.y() - next.y()));
    w = next;
  }
  return flips;
}

struct FreeRun {
  std::vector<double> flips;
  double max_energy_error = 0.0;
  double max_l_error = 0.0;
};
// Integrates with freeRotation; omega_y is read from the state (q, L) after each step.
FreeRun run(const Vec3& inertia, const Vec3& w0_body, double dt, double t_end) {
  FreeRun out;
  Quat q = Quat(Eigen::AngleAxisd(0.4, Vec3(0.3, -1, 0.5).normalized()));  // any initial pose
  const Vec3 inv = inertia.cwiseInverse();
  const Vec3 l = q * inertia.cwiseProduct(w0_body);
  const double e0 = rotationalEnergy(q, l, inv);
  double wy = w0_body.y();
  const long steps = std::lround(t_end / dt);
  for (long s = 1; s <= steps; ++s) {
    freeRotation(q, l, inertia, dt);
    const Vec3 wb = inv.cwiseProduct(q.conjugate() * l);  // body-frame omega
    if ((wb.y() > 0.0) != (wy > 0.0)) out.flips.push_back((static_cast<double>(s) - 1.0 + wy / (wy - wb.y())) * dt);
    wy = wb.y();
    out.max_energy_error = std::max(out.max_energy_error, std::abs(rotationalEnergy(q, l, inv) / e0 - 1.0));
    // Angular momentum rebuilt from the body-frame state: R(q) I omega_body.
    out.max_l_error = std::max(out.max_l_error, (q * inertia.cwiseProduct(wb) - l).norm() / l.norm());
  }
  return out;
}
}  // namespace

TEST(RigidRotation, DzhanibekovFlipConservesMomentumAndEnergy) {
  // Box 0.1 x 0.2 x 0.3 m of rock spun about its intermediate axis (y) with a small perturbation.
  const ConvexPolyhedron box = ConvexPolyhedron::box(Vec3(0.1, 0.2, 0.3));
  const Vec3 inertia = 2930.0 * box.principalInertiaPerDensity_m5();
  EXPECT_NEAR(inertia.x(), 0.19045, 1e-5);
  EXPECT_NEAR(inertia.y(), 0.1465, 1e-5);
  const Vec3 w0(0.01, 10.0, 0.01);
  const FreeRun r = run(inertia, w0, 1e-4, 10.0);
  const std::vector<double> ref = referenceFlips(w0, inertia, 1e-5, 10.0);
  ASSERT_GE(ref.size(), 3u);  // about 1.53, 5.04, 8.56 s
  ASSERT_EQ(r.flips.size(), ref.size());
  for (std::size_t k = 0; k < ref.size(); ++k) EXPECT_NEAR(r.flips[k], ref[k], 0.01 * ref[k]) << k;
  EXPECT_LT(r.max_energy_error, 1e-6);
  EXPECT_LT(r.max_l_error, 1e-12);
  RecordProperty("flip_1_s", std::to_string(r.flips[0]));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", r.max_energy_error);
  RecordProperty("max_energy_error", buf);
}

TEST(RigidRotation, EnergyErrorIsSecondOrderWithoutDrift) {
  const Vec3 inertia(0.19045, 0.1465, 0.07325), w0(0.01, 10.0, 0.01);
  const double e1 = run(inertia, w0, 2e-3, 10.0).max_energy_error;
  const double e2 = run(inertia, w0, 1e-3, 10.0).max_energy_error;
  // Halving dt divides the (bounded) error by about 4: a second-order symplectic method.
  EXPECT_GT(e1 / e2, 3.0);
  EXPECT_LT(e1 / e2, 5.0);
}

TEST(RigidRotation, SymmetricTopPrecessesAsTheClosedForm) {
  // Box a x a x c: I_x = I_y = I1, I_z = I3. Torque-free, the body-frame omega turns about the
  // symmetry axis at Omega = (I3 - I1)/I1 w3, and the symmetry axis turns about L at |L|/I1.
  const ConvexPolyhedron box = ConvexPolyhedron::box(Vec3(0.2, 0.2, 0.5));
  const Vec3 inertia = 2930.0 * box.principalInertiaPerDensity_m5();
  const double i1 = inertia.x(), i3 = inertia.z();
  ASSERT_NEAR(inertia.y(), i1, 1e-12 * i1);
  const double wp = 1.5, w3 = 4.0, t_end = 5.0, dt = 1e-4;
  Quat q = Quat(Eigen::AngleAxisd(0.9, Vec3(1, 1, 0).normalized()));
  const Vec3 l = q * inertia.cwiseProduct(Vec3(wp, 0.0, w3));
  const Vec3 axis0 = q * Vec3::UnitZ();
  const long steps = std::lround(t_end / dt);
  for (long s = 0; s < steps; ++s) freeRotation(q, l, inertia, dt);
  const double omega = (i3 - i1) / i1 * w3;
  const Vec3 wb = inertia.cwiseInverse().cwiseProduct(q.conjugate() * l);
  EXPECT_NEAR(wb.x(), wp * std::cos(omega * t_end), 1e-6 * wp);
  EXPECT_NEAR(wb.y(), wp * std::sin(omega * t_end), 1e-6 * wp);
  EXPECT_NEAR(wb.z(), w3, 1e-6 * w3);  // exact in the flow, O(dt^2) in the splitting
  const Vec3 axis_expected = Eigen::AngleAxisd(l.norm() / i1 * t_end, l.normalized()) * axis0;
  EXPECT_LT((q * Vec3::UnitZ() - axis_expected).norm(), 1e-6);
}
