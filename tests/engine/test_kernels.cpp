// The contact kernels and the integrator on their own (issue 27): two or three bodies in a
// ParticleStore with the engine's columns, a built NeighborList, a ContactSetup and a StepContext,
// no Simulation. Forces, torques and energies against the closed forms of docs/MODEL.md §1 and
// docs/POLYHEDRA.md §4 computed here from E, nu and the radii (not through HertzMindlin); where
// the polyhedral law has no closed form (tilted or offset bodies), the force and torque against
// finite differences of the energy it books.
#include <rocksweep/engine/contact/contact_queries.hpp>
#include <rocksweep/engine/contact/contact_setup.hpp>
#include <rocksweep/engine/contact/polyhedral_contacts.hpp>
#include <rocksweep/engine/contact/sphere_kernels.hpp>
#include <rocksweep/engine/contact/virtual_unloading.hpp>
#include <rocksweep/engine/engine_columns.hpp>
#include <rocksweep/engine/integrate/time_step.hpp>
#include <rocksweep/engine/integrate/verlet.hpp>
#include <rocksweep/engine/material.hpp>

#include <gtest/gtest.h>

#include "support/kernel_rig.hpp"

#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

using namespace rocksweep::engine;

namespace {

// Rock (material 0) and the ground (material 1).
constexpr double kRockE_Pa = 30e9, kRockNu = 0.25, kRockRho_kg_m3 = 2700.0;
constexpr double kGroundE_Pa = 60e9, kGroundNu = 0.2;
constexpr double kFriction = 0.5;

// 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2; 1/G* = 2(2 - nu1)(1 + nu1)/E1 + 2(2 - nu2)(1 + nu2)/E2.
double eStar(double e1, double nu1, double e2, double nu2) { return 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2); }
double gStar(double e1, double nu1, double e2, double nu2) {
  return 1.0 / (2.0 * (2.0 - nu1) * (1.0 + nu1) / e1 + 2.0 * (2.0 - nu2) * (1.0 + nu2) / e2);
}
const double kRockRockEStar = eStar(kRockE_Pa, kRockNu, kRockE_Pa, kRockNu);
const double kRockGroundEStar = eStar(kRockE_Pa, kRockNu, kGroundE_Pa, kGroundNu);
const double kRockRockGStar = gStar(kRockE_Pa, kRockNu, kRockE_Pa, kRockNu);

double hertzForce_N(double e_star, double r_eff, double delta) {
  return 4.0 / 3.0 * e_star * std::sqrt(r_eff) * std::pow(delta, 1.5);
}
double hertzEnergy_J(double e_star, double r_eff, double delta) {
  return 8.0 / 15.0 * e_star * std::sqrt(r_eff) * std::pow(delta, 2.5);
}
// Damping coefficient of the restitution calibration, 2 sqrt(5/6) |beta| sqrt(S_n m*).
double normalDamping(double restitution, double sn, double m_eff) {
  const double ln_e = std::log(restitution);
  const double beta = ln_e / std::sqrt(ln_e * ln_e + std::numbers::pi * std::numbers::pi);
  return 2.0 * std::sqrt(5.0 / 6.0) * std::abs(beta) * std::sqrt(sn * m_eff);
}
double sphereMass_kg(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r * kRockRho_kg_m3; }
// Radius of the sphere of a cube's volume (the polyhedral law's R*).
double cubeEquivalentRadius_m(double side) { return side * std::cbrt(3.0 / (4.0 * std::numbers::pi)); }

// The explicit state the kernels read, built as Simulation's constructor builds it.
struct Bench : rocksweep::testing::KernelRig {
  std::optional<PolyhedralContacts> poly;

  explicit Bench(double restitution, double dt_s = 1e-6) {
    Material rock, ground;
    rock.name = "rock", ground.name = "ground";
    rock.youngs_modulus_Pa = rock.unscaled_youngs_modulus_Pa = kRockE_Pa;
    rock.poisson_ratio = kRockNu;
    rock.density_kg_m3 = kRockRho_kg_m3;
    ground.youngs_modulus_Pa = ground.unscaled_youngs_modulus_Pa = kGroundE_Pa;
    ground.poisson_ratio = kGroundNu;
    ground.density_kg_m3 = kRockRho_kg_m3;
    materials = {rock, ground};
    pairTable([&](std::size_t a, std::size_t b) {
      return makePairCoefficients(materials[a], materials[b], restitution, kFriction, 0.0);
    });
    step.dt_s = dt_s;
  }

  std::size_t sphere(const Vec3& x, double r, const Vec3& v = Vec3::Zero()) {
    ParticleInit p;
    p.position_m = x;
    p.velocity_m_s = v;
    p.radius_m = r;
    p.mass_kg = sphereMass_kg(r);
    return store.append(p);
  }
  std::size_t cube(const Vec3& x, double side, const Quat& q = Quat::Identity()) {
    ParticleInit p;
    p.polyhedron = std::make_shared<const shape::ConvexPolyhedron>(shape::ConvexPolyhedron::box(Vec3::Constant(side)));
    p.position_m = x;
    p.orientation = q;
    p.mass_kg = kRockRho_kg_m3 * side * side * side;
    return store.append(p);
  }
  // After the bodies are in: the columns, the neighbour list and the polyhedral pairs.
  void ready() {
    sphereColumns();
    if (store.hasPolyhedra()) {
      cols.shape_ground = store.addTypedColumn<ShapeContact>();
      cols.world = store.addTypedColumn<shape::WorldPolyhedron>();
      cols.inv_inertia_world = store.addTypedColumn<Eigen::Matrix3d>(Eigen::Matrix3d::Zero());
      poly.emplace();
      poly->refresh(store);
    }
    nl.build(store.position(), store.radius(), 0.01);
    if (poly) poly->rebuildPairs(store, nl);
  }
  void ground(double z_m, double g_m_s2 = 0.0) {
    setup.has_ground = true;
    setup.ground_z_m = z_m;
    setup.gravity = Gravity(g_m_s2);
    setup.gravity_m_s2 = g_m_s2;
  }
  // One evaluation in the step loop's order.
  template <bool kCommit>
  void forces() {
    tally = ContactTally{};
    startForces<false, false, kCommit>(store, cols, setup);
    spherePairForces<false, false, kCommit>(store, nl, cols, setup, step, tally);
    if (setup.has_ground) sphereGroundForces<false, false, kCommit>(store, cols, setup, step, tally);
    if (poly) poly->forces<false, kCommit>(store, cols, setup, step, tally);
  }
  ContactView view() const { return ContactView{store, nl, cols, setup, poly ? &*poly : nullptr}; }
  double energy_J(std::vector<std::size_t> indices) const { return elasticEnergy_J(view(), indices); }
  Vec3 f(std::size_t i) const { return store.force()[i]; }
  Vec3 tq(std::size_t i) const { return store.torque()[i]; }
};

void expectVecNear(const Vec3& got, const Vec3& want, double tol, const char* what) {
  EXPECT_LE((got - want).norm(), tol) << what << ": got (" << got.transpose() << "), want (" << want.transpose() << ")";
}

// ---------------------------------------------------------------------------------------------
// Sphere pair.

constexpr double kR0 = 0.05, kR1 = 0.03, kDelta = 2e-5;
const Vec3 kLine = Vec3(1.0, 2.0, 2.0) / 3.0;  // line of centres, from sphere 0 to sphere 1

TEST(SphereKernels, PairAtRestPushesApartWithTheHertzForceAndNoTorque) {
  Bench b(0.5);
  const Vec3 x0(0.1, -0.2, 0.3);
  b.sphere(x0, kR0);
  b.sphere(x0 + (kR0 + kR1 - kDelta) * kLine, kR1);
  b.ready();
  const double f_hertz = hertzForce_N(kRockRockEStar, kR0 * kR1 / (kR0 + kR1), kDelta);
  b.forces<true>();
  expectVecNear(b.f(1), f_hertz * kLine, 1e-9 * f_hertz, "force on sphere 1");
  expectVecNear(b.f(0), -f_hertz * kLine, 1e-9 * f_hertz, "force on sphere 0");
  EXPECT_EQ(b.tq(0), Vec3::Zero());
  EXPECT_EQ(b.tq(1), Vec3::Zero());
  EXPECT_EQ(b.tally.awake_contacts, 1u);
  EXPECT_NEAR(b.tally.max_overlap_fraction, kDelta / kR1, 1e-9 * kDelta / kR1);
  EXPECT_EQ(b.tally.damping_J, 0.0);  // nothing moves
  // The predictor pass (no commit) gives the same force.
  b.forces<false>();
  expectVecNear(b.f(1), f_hertz * kLine, 1e-9 * f_hertz, "force on sphere 1, predictor");
  // Stored energy (8/15) E* sqrt(R*) delta^2.5, whichever sphere is asked about.
  const double u = hertzEnergy_J(kRockRockEStar, kR0 * kR1 / (kR0 + kR1), kDelta);
  EXPECT_NEAR(b.energy_J({0}), u, 1e-9 * u);
  EXPECT_NEAR(b.energy_J({0, 1}), u, 1e-9 * u);  // one contact, counted once
}

// Sphere 1 slides past sphere 0 at v_t (perpendicular to the line of centres), first contact.
struct SlidingPair {
  double r_eff = kR0 * kR1 / (kR0 + kR1), m_eff = 0.0, fn = 0.0, st = 0.0, ct = 0.0;
  Vec3 vt, n = kLine;
  SlidingPair(Bench& b, double vt_m_s) {
    vt = vt_m_s * Vec3(2.0, -1.0, 0.0).normalized();  // . kLine = 0
    const Vec3 x0(0.1, -0.2, 0.3);
    b.sphere(x0, kR0);
    b.sphere(x0 + (kR0 + kR1 - kDelta) * kLine, kR1, vt);
    b.ready();
    m_eff = 1.0 / (1.0 / sphereMass_kg(kR0) + 1.0 / sphereMass_kg(kR1));
    fn = hertzForce_N(kRockRockEStar, r_eff, kDelta);
    const double sn = 2.0 * kRockRockEStar * std::sqrt(r_eff * kDelta);
    st = 8.0 * kRockRockGStar * std::sqrt(r_eff * kDelta);
    ct = normalDamping(0.5, sn, m_eff) * std::sqrt(st / sn);
  }
};

TEST(SphereKernels, PairSlidingTangentialForceIsTheMindlinSpringPlusDampingWithTorquesRCrossF) {
  const double dt = 1e-5;
  Bench b(0.5, dt);
  const SlidingPair p(b, 0.05);
  b.forces<true>();
  // Spring -S_t h with h = v_t dt (a new contact), damping -c_t v_t; below the cap mu F_n.
  const Vec3 fs = -p.st * (p.vt * dt);
  const Vec3 ft = fs - p.ct * p.vt;
  ASSERT_LT(ft.norm(), kFriction * p.fn);
  ASSERT_GT(fs.norm(), 0.1 * ft.norm());  // the spring is a visible part of it
  const Vec3 f1 = p.fn * p.n + ft;
  expectVecNear(b.f(1), f1, 1e-9 * p.fn, "force on the sliding sphere");
  expectVecNear(b.f(0), -f1, 1e-9 * p.fn, "force on the other sphere");
  const auto hist = b.nl.history();
  const std::int64_t e = b.nl.find(0, 1);
  ASSERT_GE(e, 0);
  expectVecNear(hist[static_cast<std::size_t>(e)].spring_m, p.vt * dt, 1e-12 * p.vt.norm() * dt, "spring history");
  expectVecNear(hist[static_cast<std::size_t>(e)].spring_force_N, fs, 1e-9 * fs.norm(), "spring force");
  // Torques r x F about each centre, the contact point a_i = r_i - delta/2 from it along the line.
  const double a0 = kR0 - 0.5 * kDelta, a1 = kR1 - 0.5 * kDelta;
  const double t_scale = kR0 * ft.norm();
  expectVecNear(b.tq(0), (a0 * p.n).cross(Vec3(-f1)), 1e-9 * t_scale, "torque on sphere 0");
  expectVecNear(b.tq(1), (-a1 * p.n).cross(f1), 1e-9 * t_scale, "torque on sphere 1");
  EXPECT_GT(b.tq(0).norm(), 0.5 * t_scale);
}

TEST(SphereKernels, PairSlidingFastIsCappedAtCoulombAndTheSpringShortened) {
  const double dt = 1e-4;
  Bench b(0.5, dt);
  const SlidingPair p(b, 1.0);
  ASSERT_GT(p.st * p.vt.norm() * dt, 2.0 * kFriction * p.fn);  // the spring alone exceeds the cap
  b.forces<true>();
  // Sliding: |F_t| = mu F_n against the slip, no tangential damping, |h| = mu F_n / S_t.
  const Vec3 ft = -kFriction * p.fn * p.vt.normalized();
  expectVecNear(b.f(1), p.fn * p.n + ft, 1e-9 * p.fn, "force on the sliding sphere");
  expectVecNear(b.f(0), -(p.fn * p.n + ft), 1e-9 * p.fn, "force on the other sphere");
  const PairState& h = b.nl.history()[static_cast<std::size_t>(b.nl.find(0, 1))];
  EXPECT_NEAR(h.spring_m.norm(), kFriction * p.fn / p.st, 1e-9 * kFriction * p.fn / p.st);
  EXPECT_NEAR(h.spring_m.normalized().dot(p.vt.normalized()), 1.0, 1e-12);
  const double a1 = kR1 - 0.5 * kDelta;
  expectVecNear(b.tq(1), (-a1 * p.n).cross(ft), 1e-9 * kR1 * ft.norm(), "torque on sphere 1");
}

// ---------------------------------------------------------------------------------------------
// Sphere on the ground.

TEST(SphereKernels, GroundPushesUpWithHertzPlusGravityAndStoresTheHertzEnergy) {
  Bench b(0.5);
  const double zg = 0.25, g = 9.81;
  b.ground(zg, g);
  b.sphere(Vec3(0.3, -0.1, zg + kR0 - kDelta), kR0);
  b.ready();
  b.forces<true>();
  const double f_hertz = hertzForce_N(kRockGroundEStar, kR0, kDelta);
  const double weight = sphereMass_kg(kR0) * g;
  ASSERT_GT(weight, 1e-3 * f_hertz);  // both terms far above the tolerance
  expectVecNear(b.f(0), Vec3(0.0, 0.0, f_hertz - weight), 1e-9 * f_hertz, "force on the sphere");
  EXPECT_EQ(b.tq(0), Vec3::Zero());
  EXPECT_EQ(b.tally.ground_impacts, 1u);
  EXPECT_EQ(b.store.column(b.cols.ground_active)[0], 1u);
  const double u = hertzEnergy_J(kRockGroundEStar, kR0, kDelta);
  EXPECT_NEAR(b.energy_J({0}), u, 1e-9 * u);
  // startForces alone: the weight and nothing else.
  startForces<false, false, true>(b.store, b.cols, b.setup);
  EXPECT_EQ(b.f(0), Vec3(0.0, 0.0, -weight));
}

// ---------------------------------------------------------------------------------------------
// Polyhedra.

constexpr double kSide = 0.2;

TEST(PolyhedralKernel, CubeFaceDownOnTheGroundFeelsFourHertzCornersAndNoTorque) {
  Bench b(0.5);
  const double zg = -0.1, depth = 1e-4;
  b.ground(zg);
  b.cube(Vec3(0.4, 0.2, zg + 0.5 * kSide - depth), kSide);
  b.ready();
  b.forces<true>();
  const double r_eq = cubeEquivalentRadius_m(kSide);
  const double f_want = 4.0 * hertzForce_N(kRockGroundEStar, r_eq, depth);
  expectVecNear(b.f(0), Vec3(0.0, 0.0, f_want), 1e-9 * f_want, "force on the cube");
  EXPECT_LE(b.tq(0).norm(), 1e-9 * f_want * kSide);
  EXPECT_EQ(b.tally.ground_impacts, 1u);
  const double u = 4.0 * hertzEnergy_J(kRockGroundEStar, r_eq, depth);
  EXPECT_NEAR(b.energy_J({0}), u, 1e-9 * u);
  const std::array<std::uint8_t, 1> selected{1};
  EXPECT_NEAR(b.poly->elasticEnergy_J(b.store, b.cols, selected), u, 1e-9 * u);
}

TEST(PolyhedralKernel, CubeVertexDownOnTheGroundIsOneHertzPointUnderItsCentre) {
  Bench b(0.5);
  const double depth = 2e-4;
  b.ground(0.0);
  // The body diagonal (-1,-1,-1) turned to -z: one corner straight below the centre.
  const Quat q = Quat::FromTwoVectors(Vec3(-1.0, -1.0, -1.0).normalized(), -Vec3::UnitZ());
  b.cube(Vec3(0.0, 0.0, 0.5 * std::sqrt(3.0) * kSide - depth), kSide, q);
  b.ready();
  b.forces<true>();
  const double r_eq = cubeEquivalentRadius_m(kSide);
  const double f_want = hertzForce_N(kRockGroundEStar, r_eq, depth);
  expectVecNear(b.f(0), Vec3(0.0, 0.0, f_want), 1e-8 * f_want, "force on the cube");
  EXPECT_LE(b.tq(0).norm(), 1e-8 * f_want * kSide);
  const double u = hertzEnergy_J(kRockGroundEStar, r_eq, depth);
  EXPECT_NEAR(b.energy_J({0}), u, 1e-8 * u);
}

// Body i's energy with its pose moved by (dx, turn about its centre by the rotation vector dth).
double energyAt(Bench& b, std::size_t i, const Vec3& dx, const Vec3& dth) {
  const Vec3 x = b.store.position()[i];
  const Quat q = b.store.orientation()[i];
  b.store.position()[i] = x + dx;
  if (dth.norm() > 0.0) b.store.orientation()[i] = Quat(Eigen::AngleAxisd(dth.norm(), dth.normalized())) * q;
  b.forces<false>();
  const double u = b.energy_J({i});
  b.store.position()[i] = x;
  b.store.orientation()[i] = q;
  return u;
}

// Force and torque on body i are minus the gradient of the energy it books (central differences).
void expectConservative(Bench& b, std::size_t i, double step_m, double size_m) {
  b.forces<false>();
  const Vec3 f = b.f(i), t = b.tq(i);
  ASSERT_GT(f.norm(), 0.0);
  Vec3 grad_x, grad_th;
  for (int k = 0; k < 3; ++k) {
    const Vec3 e = step_m * Vec3::Unit(k), r = (step_m / size_m) * Vec3::Unit(k);
    grad_x[k] = (energyAt(b, i, e, Vec3::Zero()) - energyAt(b, i, -e, Vec3::Zero())) / (2.0 * step_m);
    grad_th[k] = (energyAt(b, i, Vec3::Zero(), r) - energyAt(b, i, Vec3::Zero(), -r)) / (2.0 * r[k]);
  }
  expectVecNear(f, -grad_x, 1e-7 * f.norm(), "force against -dU/dx");
  expectVecNear(t, -grad_th, 1e-7 * f.norm() * size_m, "torque against -dU/dtheta");
  b.forces<false>();  // the pose as it was
}

TEST(PolyhedralKernel, TiltedCubeOnTheGroundIsPushedByTheGradientOfItsCornerEnergy) {
  Bench b(0.5);
  b.ground(0.0);
  // Tilted about x and y: four corners below the plane at four different depths.
  const Quat q = Quat(Eigen::AngleAxisd(0.01, Vec3::UnitX())) * Quat(Eigen::AngleAxisd(0.004, Vec3::UnitY()));
  const double drop = 0.5 * kSide * (std::abs(std::sin(0.01)) + std::abs(std::sin(0.004)));
  b.cube(Vec3(0.0, 0.0, 0.5 * kSide + drop - 3.0e-3), kSide, q);
  b.ready();
  b.forces<false>();
  EXPECT_GT(b.tq(0).norm(), 1e-3 * b.f(0).norm() * kSide);  // a tilted face is pushed back
  expectConservative(b, 0, 1e-7, kSide);
}

TEST(PolyhedralKernel, CubeOnCubeFaceToFaceIsHertzOnTwiceTheOverlapEqualAndOpposite) {
  Bench b(0.5);
  const double big = 0.4, depth = 1e-4;
  const std::size_t a = b.cube(Vec3(0.1, 0.2, -0.3), big);
  const std::size_t c = b.cube(Vec3(0.1, 0.2, -0.3 + 0.5 * (big + kSide) - depth), kSide);
  b.ready();
  ASSERT_EQ(b.poly->pairs().size(), 1u);
  b.forces<true>();
  // Volume depth h = 2 delta; U = (8/15) E* sqrt(R*) h^2.5 and F = -U'(h) dh/dz = 2 U'(h).
  const double r_star = 1.0 / (1.0 / cubeEquivalentRadius_m(big) + 1.0 / cubeEquivalentRadius_m(kSide));
  const double f_want = 2.0 * hertzForce_N(kRockRockEStar, r_star, 2.0 * depth);
  expectVecNear(b.f(c), Vec3(0.0, 0.0, f_want), 1e-8 * f_want, "force on the upper cube");
  expectVecNear(b.f(a), Vec3(0.0, 0.0, -f_want), 1e-8 * f_want, "force on the lower cube");
  EXPECT_LE(b.tq(a).norm(), 1e-8 * f_want * big);
  EXPECT_LE(b.tq(c).norm(), 1e-8 * f_want * kSide);
  const double u = hertzEnergy_J(kRockRockEStar, r_star, 2.0 * depth);
  EXPECT_NEAR(b.energy_J({c}), u, 1e-8 * u);
  EXPECT_NEAR(b.energy_J({a, c}), u, 1e-8 * u);
}

TEST(PolyhedralKernel, OffsetTiltedCubeOnCubeConservesMomentumAndFollowsItsEnergy) {
  Bench b(0.5);
  const double big = 0.4;
  const Vec3 xa(0.1, 0.2, -0.3);
  const std::size_t a = b.cube(xa, big);
  const Quat q(Eigen::AngleAxisd(0.02, Vec3(1.0, 2.0, 0.0).normalized()));
  const std::size_t c = b.cube(xa + Vec3(0.05, -0.03, 0.5 * (big + kSide) - 1.5e-3), kSide, q);
  b.ready();
  b.forces<false>();
  const Vec3 fa = b.f(a), fc = b.f(c);
  ASSERT_GT(fc.z(), 0.0);
  expectVecNear(fa, -fc, 1e-12 * fc.norm(), "equal and opposite forces");
  // Angular momentum: the torques about the centres plus the moments of the forces cancel.
  const Vec3 moment = b.tq(a) + b.tq(c) + b.store.position()[a].cross(fa) + b.store.position()[c].cross(fc);
  EXPECT_LE(moment.norm(), 1e-9 * fc.norm() * big);
  expectConservative(b, c, 1e-7, kSide);
}

TEST(PolyhedralKernel, SphereOnACubeFaceIsHertzWithTheEquivalentRadiusAndLeverArm) {
  Bench b(0.5);
  const double rs = 0.05, depth = 5e-5, off_x = 0.03;
  const Vec3 xa(0.0, 0.0, 1.0);
  const std::size_t a = b.cube(xa, kSide);
  const std::size_t s = b.sphere(xa + Vec3(off_x, 0.0, 0.5 * kSide + rs - depth), rs);
  b.ready();
  b.forces<true>();
  const double r_star = 1.0 / (1.0 / cubeEquivalentRadius_m(kSide) + 1.0 / rs);
  const double f_want = hertzForce_N(kRockRockEStar, r_star, depth);
  expectVecNear(b.f(s), Vec3(0.0, 0.0, f_want), 1e-9 * f_want, "force on the sphere");
  expectVecNear(b.f(a), Vec3(0.0, 0.0, -f_want), 1e-9 * f_want, "force on the cube");
  EXPECT_LE(b.tq(s).norm(), 1e-9 * f_want * rs);  // along the sphere's radius
  // On the cube: r x F with the lever off_x along x and the force along -z.
  expectVecNear(b.tq(a), Vec3(0.0, off_x * f_want, 0.0), 1e-9 * f_want * kSide, "torque on the cube");
  const double u = hertzEnergy_J(kRockRockEStar, r_star, depth);
  EXPECT_NEAR(b.energy_J({s}), u, 1e-9 * u);
}

// ---------------------------------------------------------------------------------------------
// Virtual unloading.

TEST(UnloadingKernel, SphereOnTheGroundLeavesUpwardWithItsStoredEnergy) {
  for (const double e : {1.0, 0.5}) {
    SCOPED_TRACE(e);
    Bench b(e);
    const double delta = 1e-4;
    b.ground(0.0, 9.81);
    b.sphere(Vec3(0.2, 0.1, kR0 - delta), kR0);
    b.ready();
    b.forces<true>();
    const double u = hertzEnergy_J(kRockGroundEStar, kR0, delta);
    const ContactUnloading out = unloadContacts(0, 0.0, b.store, b.nl, b.cols, b.setup, nullptr);
    EXPECT_EQ(out.contacts, 1u);
    EXPECT_FALSE(out.pinned);
    EXPECT_NEAR(out.elastic_normal_J, u, 1e-12 * u);
    EXPECT_NEAR(out.kinetic_gain_J + out.damping_J, out.elastic_normal_J, 1e-6 * u);
    const Vec3 v = b.store.velocity()[0];
    EXPECT_EQ(v.x(), 0.0);
    EXPECT_EQ(v.y(), 0.0);
    EXPECT_GT(v.z(), 0.0);
    EXPECT_NEAR(0.5 * sphereMass_kg(kR0) * v.squaredNorm(), out.kinetic_gain_J, 1e-9 * u);
    if (e == 1.0) {
      EXPECT_NEAR(out.kinetic_gain_J, u, 1e-6 * u);  // no damping: all of it comes back
      EXPECT_LE(std::abs(out.damping_J), 1e-6 * u);
    } else {
      EXPECT_GT(out.damping_J, 0.05 * u);
      EXPECT_LT(out.kinetic_gain_J, 0.95 * u);
    }
  }
}

TEST(UnloadingKernel, FreePairSharesTheEnergyAndKeepsMomentum) {
  Bench b(1.0);
  const Vec3 x0(0.0, 0.0, 2.0);
  b.sphere(x0, kR0);
  b.sphere(x0 + (kR0 + kR1 - kDelta) * kLine, kR1);
  b.ready();
  b.forces<true>();  // the partner's present force decides whether it is backed
  const double u = hertzEnergy_J(kRockRockEStar, kR0 * kR1 / (kR0 + kR1), kDelta);
  const ContactUnloading out = unloadContacts(0, 0.0, b.store, b.nl, b.cols, b.setup, nullptr);
  EXPECT_EQ(out.contacts, 1u);
  EXPECT_EQ(out.backed_partners, 0u);
  EXPECT_NEAR(out.kinetic_gain_J, u, 1e-6 * u);
  const double m0 = sphereMass_kg(kR0), m1 = sphereMass_kg(kR1);
  const Vec3 v0 = b.store.velocity()[0], v1 = b.store.velocity()[1];
  const Vec3 p = m0 * v0 + m1 * v1;
  EXPECT_LE(p.norm(), 1e-9 * m1 * v1.norm());
  EXPECT_NEAR(v1.normalized().dot(kLine), 1.0, 1e-9);  // apart along the line of centres
  EXPECT_NEAR(0.5 * m0 * v0.squaredNorm() + 0.5 * m1 * v1.squaredNorm(), u, 1e-6 * u);
}

TEST(UnloadingKernel, SphereSqueezedOnALineIsPinnedAndCrushed) {
  Bench b(0.5);
  const Vec3 x(0.0, 0.0, 1.0), drift(0.1, 0.0, -0.2);  // all three move together
  const double gap = 2.0 * kR0 - kDelta;
  b.sphere(x - gap * Vec3::UnitX(), kR0, drift);
  const std::size_t i = b.sphere(x, kR0, drift);
  b.sphere(x + gap * Vec3::UnitX(), kR0, drift);
  b.ready();
  b.forces<true>();
  EXPECT_LE(b.f(i).norm(), 1e-9 * b.f(0).norm());  // the pushes cancel
  const ContactUnloading out = unloadContacts(i, 0.0, b.store, b.nl, b.cols, b.setup, nullptr);
  const double u = 2.0 * hertzEnergy_J(kRockRockEStar, 0.5 * kR0, kDelta);
  EXPECT_EQ(out.contacts, 2u);
  EXPECT_TRUE(out.pinned);
  EXPECT_NEAR(out.elastic_normal_J, u, 1e-12 * u);
  EXPECT_EQ(out.crushing_J, out.elastic_normal_J);
  EXPECT_EQ(out.kinetic_gain_J, 0.0);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(b.store.velocity()[k], drift) << k;
}

// ---------------------------------------------------------------------------------------------
// Integration.

TEST(VerletKernel, ConstantForceAndTorqueEndOnTheExactParabola) {
  ParticleStore store;
  ParticleInit p;
  p.position_m = Vec3(0.1, -0.3, 2.0);
  p.velocity_m_s = Vec3(0.5, 0.0, -1.0);
  p.angular_velocity_rad_s = Vec3(0.0, 2.0, 0.0);
  p.radius_m = 0.05;
  p.mass_kg = 2.0;
  store.append(p);
  const std::vector<Vec3> x_at_build{p.position_m};
  const Vec3 force(1.0, -2.0, -19.62), torque(0.01, 0.0, -0.02);
  const double inertia = 0.4 * p.mass_kg * p.radius_m * p.radius_m;
  const double dt = 1e-3;
  const int n = 1000;
  double friction_J = 0.0;
  DriftSummary drift;
  for (int s = 0; s < n; ++s) {
    // The kernels would set these between the two halves; a constant force leaves them as they are.
    store.force()[0] = force;
    store.torque()[0] = torque;
    drift = kickAndDrift(store, x_at_build, nullptr, nullptr, dt, friction_J);
    kick(store, nullptr, nullptr, dt, friction_J);
  }
  const double t = n * dt;
  const Vec3 a = force / p.mass_kg;
  const Vec3 x_want = p.position_m + p.velocity_m_s * t + 0.5 * a * t * t;
  expectVecNear(store.position()[0], x_want, 1e-12 * x_want.norm(), "position");
  expectVecNear(store.velocity()[0], p.velocity_m_s + a * t, 1e-12 * (a * t).norm(), "velocity");
  expectVecNear(store.angularVelocity()[0], p.angular_velocity_rad_s + torque / inertia * t,
                1e-12 * (torque / inertia * t).norm(), "angular velocity");
  // The last drift's displacement from the build position.
  const Vec3 d = x_want - p.position_m;
  EXPECT_NEAR(drift.max_displacement2_m2, d.squaredNorm(), 1e-10 * d.squaredNorm());
  EXPECT_EQ(friction_J, 0.0);  // no rolling torque: nothing booked
}

TEST(VerletKernel, SleepersStayPut) {
  ParticleStore store;
  ParticleInit p;
  p.radius_m = 0.05;
  p.mass_kg = 1.0;
  p.velocity_m_s = Vec3(1.0, 0.0, 0.0);
  store.append(p);
  store.append(p);
  store.force()[0] = store.force()[1] = Vec3(0.0, 0.0, -9.81);
  const std::vector<Vec3> x_at_build(2, Vec3::Zero());
  const std::array<std::uint8_t, 2> asleep{0, 1};
  double friction_J = 0.0;
  const DriftSummary drift = kickAndDrift(store, x_at_build, asleep.data(), nullptr, 1e-3, friction_J);
  kick(store, asleep.data(), nullptr, 1e-3, friction_J);
  EXPECT_EQ(drift.sleeping_particle_steps, 1u);
  EXPECT_GT(store.position()[0].norm(), 0.0);
  EXPECT_EQ(store.position()[1], Vec3::Zero());
  EXPECT_EQ(store.velocity()[1], p.velocity_m_s);
}

TEST(VerletKernel, PolyhedronUnderAConstantTorqueAboutAPrincipalAxisTurnsOnTheParabola) {
  ParticleStore store;
  ParticleInit p;
  p.polyhedron = std::make_shared<const shape::ConvexPolyhedron>(shape::ConvexPolyhedron::box(Vec3(0.2, 0.3, 0.4)));
  p.mass_kg = kRockRho_kg_m3 * 0.2 * 0.3 * 0.4;
  store.append(p);
  const double iz = store.principalInertia()[0].z();
  const Vec3 torque(0.0, 0.0, 5.0);
  const std::vector<std::uint32_t> polyhedra{0};
  const double dt = 1e-3;
  const int n = 500;
  for (int s = 0; s < n; ++s) {
    store.torque()[0] = torque;
    kickPolyhedra(store, polyhedra, nullptr, 0.5 * dt, dt);
    kickPolyhedra(store, polyhedra, nullptr, 0.5 * dt, 0.0);
  }
  const double t = n * dt, angle = 0.5 * torque.z() / iz * t * t;
  ASSERT_GT(angle, 0.1);
  ASSERT_LT(angle, 3.0);
  const Quat q = store.orientation()[0];
  EXPECT_NEAR(2.0 * std::atan2(q.z(), q.w()), angle, 1e-10 * angle);
  EXPECT_NEAR(std::hypot(q.x(), q.y()), 0.0, 1e-12);
  expectVecNear(store.angularMomentum()[0], torque * t, 1e-12 * torque.norm() * t, "angular momentum");
  expectVecNear(store.angularVelocity()[0], torque * t / iz, 1e-10 * torque.norm() * t / iz, "angular velocity");
}

}  // namespace

// The time step of a scene with polyhedra (integrate/time_step.hpp, docs/POLYHEDRA.md §4): a
// body's Hertz bound takes the speeds of the pairs in the neighbour list (its own plus its fastest
// partner's, contact energy counted as approach speed), not twice the fastest body's; it holds
// until a pair outgrows the speed the step allows, and goes up again once the bodies slow down.
TEST(Kernels, PolyhedralTimeStepTakesThePairsThatCanTouch) {
  Bench b(0.5);
  const double side = 0.2;
  const std::size_t c0 = b.cube(Vec3::Zero(), side), c1 = b.cube(Vec3(side + 0.005, 0, 0), side);
  const std::size_t far = b.cube(Vec3(10, 0, 0), side);
  b.store.velocity()[c0] = Vec3(0.1, 0, 0);
  b.store.velocity()[far] = Vec3(-20, 0, 0);  // in no pair: it cannot touch anything before a rebuild
  b.ready();
  ASSERT_EQ(b.nl.pairs(), 1u);
  const shape::ConvexPolyhedron& shape = b.store.polyhedron(c0);
  const double m = kRockRho_kg_m3 * side * side * side;
  const double m_h = m / std::max(shape.rotationalMassFactor(), 4.0);  // lever arms or a face's 4 corners
  const double req = cubeEquivalentRadius_m(side);
  // Half the sphere's bound, 2.87 (m*^2 / (R* E*^2 v))^(1/5), with m* = m_h / 2, R* = req / 2.
  const auto pairBound = [&](double v) {
    return 0.5 * 2.87 * std::pow(0.25 * m_h * m_h / (0.5 * req * kRockRockEStar * kRockRockEStar * v), 0.2);
  };
  const std::vector<double> no_energy(3, 0.0);
  LocalTimeStep step;
  const TimeStepBounds local = step.bounds(b.store, b.materials, b.setup, b.nl, no_energy);
  EXPECT_NEAR(local.hertz_s, pairBound(0.1), 1e-12 * pairBound(0.1));
  EXPECT_NEAR(timeStepBounds(b.store, b.materials, b.setup).hertz_s, pairBound(40.0), 1e-12 * pairBound(40.0));
  // Energy in c1's contacts: an impact under way, at the speed that stored it.
  std::vector<double> energy(3, 0.0);
  energy[c1] = 5.0;
  const double e1 = std::sqrt(2.0 * 5.0 / (0.5 * m_h));
  EXPECT_NEAR(step.bounds(b.store, b.materials, b.setup, b.nl, energy).hertz_s, pairBound(0.1 + e1), 1e-12 * pairBound(e1));

  // A fast pair: the step is Hertz-bound, and holds until the pair is 5 % faster than it allows.
  const double f = 0.2;
  b.store.velocity()[c0] = Vec3(30, 0, 0);
  const double dt_fast = step.recompute_s(b.store, b.materials, b.setup, b.nl, no_energy, f, true, 0.0);
  EXPECT_NEAR(dt_fast, f * pairBound(30.0), 1e-12 * dt_fast);
  EXPECT_TRUE(step.holds(b.store, b.nl, dt_fast));
  b.store.velocity()[c0] = Vec3(30 * 1.04, 0, 0);
  EXPECT_TRUE(step.holds(b.store, b.nl, dt_fast));
  b.store.velocity()[c0] = Vec3(30 * 1.06, 0, 0);
  EXPECT_FALSE(step.holds(b.store, b.nl, dt_fast));
  const double dt_faster = step.recompute_s(b.store, b.materials, b.setup, b.nl, no_energy, f, false, dt_fast);
  EXPECT_LT(dt_faster, dt_fast);
  // Slowed down, after the next rebuild: the step goes up again.
  b.store.velocity()[c0] = Vec3(3, 0, 0);
  b.nl.build(b.store.position(), b.store.radius(), 0.01);
  EXPECT_FALSE(step.holds(b.store, b.nl, dt_faster));
  const double dt_slow = step.recompute_s(b.store, b.materials, b.setup, b.nl, no_energy, f, false, dt_faster);
  const double rayleigh =
      std::numbers::pi * req * std::sqrt(kRockRho_kg_m3 * 2.0 * (1.0 + kRockNu) / kRockE_Pa) / (0.1631 * kRockNu + 0.8766);
  EXPECT_NEAR(local.rayleigh_s, rayleigh, 1e-12 * rayleigh);
  EXPECT_NEAR(dt_slow, f * std::min(rayleigh, pairBound(3.0)), 1e-12 * dt_slow);
  EXPECT_GT(dt_slow, dt_faster);
  // The ground: each body at its own speed, the far one included (it may land).
  b.ground(-1.0);
  // (times 2^(-1/5): what the legacy rule gave a lone body, its pair with itself)
  const double ground_far =
      std::pow(2.0, -0.2) * 0.5 * 2.87 * std::pow(m_h * m_h / (req * kRockGroundEStar * kRockGroundEStar * 20.0), 0.2);
  EXPECT_NEAR(step.bounds(b.store, b.materials, b.setup, b.nl, no_energy).hertz_s, std::min(pairBound(3.0), ground_far),
              1e-12 * ground_far);
}
