// The Hertz-Mindlin value type on its own (no Simulation): normal force, stiffness, damping and
// energy against the closed forms, the Coulomb cap, the history rotation, and the polyhedral law
// built on it giving the sphere law's force for one Hertz point.
#include <rocksweep/engine/contact_law.hpp>
#include <rocksweep/engine/shape/polyhedral_contact_law.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace rocksweep::engine;

namespace {

PairCoefficients coefficients() {
  PairCoefficients pc;
  pc.e_star_Pa = 2.0e9;
  pc.g_star_Pa = 0.8e9;
  pc.damping_factor = 0.4;
  pc.tangential_damping_ratio = std::sqrt(4.0 * pc.g_star_Pa / pc.e_star_Pa);
  pc.friction = 0.5;
  return pc;
}

// Two spheres of radius 0.05 m and 2 kg each: R* = 0.025 m, m* = 1 kg.
constexpr double kRStar = 0.025, kMStar = 1.0, kDelta = 1.0e-4, kVn = -0.8;

TEST(HertzLaw, NormalForceStiffnessAndDampingFollowTheClosedForms) {
  const PairCoefficients pc = coefficients();
  const HertzNormal n = HertzMindlin{pc}.normal(kRStar, kMStar, kDelta, kVn);
  const double f_el = 4.0 / 3.0 * pc.e_star_Pa * std::sqrt(kRStar) * std::pow(kDelta, 1.5);
  const double sn = 2.0 * pc.e_star_Pa * std::sqrt(kRStar * kDelta);
  const double cn = pc.damping_factor * std::sqrt(sn * kMStar);
  EXPECT_NEAR(n.f_el, f_el, 1e-13 * f_el);
  EXPECT_NEAR(n.sn, sn, 1e-13 * sn);
  EXPECT_NEAR(n.cn, cn, 1e-13 * cn);
  EXPECT_NEAR(n.fn, f_el - cn * kVn, 1e-13 * f_el);
  EXPECT_GT(n.fn, n.f_el);  // approaching: damping adds to the repulsion
}

TEST(HertzLaw, NormalEnergyIsTheWorkOfTheElasticForce) {
  const PairCoefficients pc = coefficients();
  const HertzMindlin law{pc};
  const double u = law.normalEnergy_J(kRStar, kDelta);
  EXPECT_NEAR(u, 8.0 / 15.0 * pc.e_star_Pa * std::sqrt(kRStar) * std::pow(kDelta, 2.5), 1e-13 * u);
  // dU/d(delta) = F_el (central difference).
  const double h = 1e-4 * kDelta;
  const double dudd = (law.normalEnergy_J(kRStar, kDelta + h) - law.normalEnergy_J(kRStar, kDelta - h)) / (2.0 * h);
  const double f_el = law.normal(kRStar, kMStar, kDelta, 0.0).f_el;
  EXPECT_NEAR(dudd, f_el, 1e-7 * f_el);
}

TEST(HertzLaw, PointFormsAgreeWithTheSphereFormForOneDepth) {
  const PairCoefficients pc = coefficients();
  const HertzMindlin law{pc};
  const double sqrt_r = std::sqrt(kRStar), s12 = std::sqrt(kDelta);
  const HertzNormal n = law.normal(kRStar, kMStar, kDelta, kVn);
  EXPECT_NEAR(law.pointsForce_N(sqrt_r, kDelta * s12), n.f_el, 1e-14 * n.f_el);
  EXPECT_NEAR(law.depthForce_N(sqrt_r, kDelta), n.f_el, 1e-14 * n.f_el);
  EXPECT_NEAR(law.pointsStiffness(sqrt_r, s12), n.sn, 1e-14 * n.sn);
  const double u = law.normalEnergy_J(kRStar, kDelta);
  EXPECT_NEAR(law.pointsEnergy_J(sqrt_r, kDelta * kDelta * s12), u, 1e-14 * u);
  EXPECT_NEAR(law.depthEnergy_J(sqrt_r, kDelta), u, 1e-14 * u);
  // Two equal points: twice the force and energy of one.
  EXPECT_NEAR(law.pointsForce_N(sqrt_r, 2.0 * kDelta * s12), 2.0 * n.f_el, 2e-14 * n.f_el);
}

TEST(HertzLaw, MindlinSpringStiffnessDampingAndEnergy) {
  const PairCoefficients pc = coefficients();
  const HertzMindlin law{pc};
  const double srd = law.sqrtRDelta(kRStar, kDelta);
  const double st = law.tangentialStiffness(srd);
  EXPECT_DOUBLE_EQ(st, 8.0 * pc.g_star_Pa * std::sqrt(kRStar * kDelta));
  EXPECT_DOUBLE_EQ(law.tangentialDamping(3.0), 3.0 * std::sqrt(4.0 * pc.g_star_Pa / pc.e_star_Pa));
  const Vec3 h(1e-5, -2e-5, 0.0);
  EXPECT_DOUBLE_EQ(HertzMindlin::springEnergy_J(st, h), 0.5 * st * 5e-10);
}

template <SpringNorm kNorm>
void checkCoulomb() {
  const PairCoefficients pc = coefficients();
  const HertzMindlin law{pc};
  const double st = 1.0e6, ct = 2.0e3, ft_max = law.frictionCap_N(100.0);
  EXPECT_DOUBLE_EQ(ft_max, 50.0);
  EXPECT_EQ(law.frictionCap_N(-5.0), 0.0);  // damping tension: no friction
  Vec3 fs, ftd;
  {  // Sticking: spring and damping as they are (|fs + ftd| = 22 N < 50 N).
    Vec3 ht(1e-5, 0.0, 0.0);
    const Vec3 vt(0.0, -10.0e-3, 0.0);
    HertzMindlin::coulomb<kNorm>(ht, vt, st, ct, ft_max, fs, ftd);
    EXPECT_EQ(ht, Vec3(1e-5, 0.0, 0.0));
    EXPECT_NEAR((fs - Vec3(-10.0, 0.0, 0.0)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((ftd - Vec3(0.0, 20.0, 0.0)).norm(), 0.0, 1e-12);
  }
  {  // Sliding: the spring alone (80 N) exceeds the cap; it is shortened to it, damping dropped.
    Vec3 ht(0.0, 8e-5, 0.0);
    HertzMindlin::coulomb<kNorm>(ht, Vec3(0.0, 1.0, 0.0), st, ct, ft_max, fs, ftd);
    EXPECT_NEAR(ht.y(), 5e-5, 1e-18);
    EXPECT_NEAR(fs.norm(), ft_max, 1e-12);
    EXPECT_NEAR(fs.y(), -ft_max, 1e-12);
    EXPECT_EQ(ftd, Vec3::Zero());
  }
  {  // Spring 40 N plus damping 20 N at right angles (44.7 N): kept; damping 60 N (72.1 N in
     // all): the total is scaled down to the cap, the spring history is not.
    Vec3 ht(4e-5, 0.0, 0.0);
    HertzMindlin::coulomb<kNorm>(ht, Vec3(0.0, -20.0e-3, 0.0), st, 0.5 * ct, ft_max, fs, ftd);
    EXPECT_NEAR((fs + ftd).norm(), std::sqrt(2000.0), 1e-12);
    HertzMindlin::coulomb<kNorm>(ht, Vec3(0.0, -30.0e-3, 0.0), st, ct, ft_max, fs, ftd);
    EXPECT_EQ(ht, Vec3(4e-5, 0.0, 0.0));
    EXPECT_NEAR((fs + ftd).norm(), ft_max, 1e-12);
    EXPECT_NEAR(fs.x() / ftd.y(), -40.0 / 60.0, 1e-14);  // direction kept
  }
}

TEST(HertzLaw, CoulombCapSticksSlidesAndScales) {
  checkCoulomb<SpringNorm::kStiffnessSquared>();
  checkCoulomb<SpringNorm::kForce>();
}

TEST(HertzLaw, HistoryRotationKeepsLengthInTheNewTangentPlane) {
  const Vec3 h(3e-5, 0.0, 4e-5);
  const Vec3 n = Vec3(0.0, 0.3, 1.0).normalized();
  const Vec3 p = HertzMindlin::rotateHistory(h, n);
  EXPECT_NEAR(p.norm(), h.norm(), 1e-18);
  EXPECT_NEAR(p.dot(n), 0.0, 1e-18);
  EXPECT_EQ(HertzMindlin::rotateHistory(Vec3::Zero(), n), Vec3::Zero());
  const Vec3 t(1e-5, -2e-5, 0.0);  // already tangent to z: unchanged
  EXPECT_EQ(HertzMindlin::rotateHistory(t, Vec3::UnitZ()), t);
}

// A sphere (as a body of the polyhedral law) pressed onto the ground at one Hertz point: the
// polyhedral law's force, energy and spring are the sphere law's.
TEST(HertzLaw, PolyhedralLawOnOnePointIsTheSphereLaw) {
  const PairCoefficients pc = coefficients();
  const double radius = 0.05, mass = 1.0, inertia = 0.4 * mass * radius * radius;
  shape::ContactGeometry g;
  g.touching = true;
  g.normal = Vec3::UnitZ();
  g.depth_m = kDelta;
  g.point_m = Vec3(0.0, 0.0, 0.0);
  g.setSinglePoint(kDelta);
  shape::BodyState ground, ball;
  ball.centre_m = Vec3(0.0, 0.0, radius - kDelta);
  ball.velocity_m_s = Vec3(0.01, 0.0, kVn);
  ball.inv_mass_1_kg = 1.0 / mass;
  ball.inv_inertia_world = Eigen::Matrix3d::Identity() / inertia;
  const shape::PolyhedralHertzLaw poly(pc);
  const double r_star = shape::PolyhedralHertzLaw::equivalentRadius(radius, INFINITY);
  EXPECT_EQ(r_star, radius);
  const double dt = 1e-6;
  const shape::ContactResponse res = poly.respond(g, r_star, ground, ball, Vec3::Zero(), dt, true);
  // The point is below the centre: no lever arm along n, m_eff = the mass.
  EXPECT_NEAR(res.effective_mass_kg, mass, 1e-15);
  const HertzMindlin law{pc};
  const HertzNormal n = law.normal(radius, mass, kDelta, kVn);
  EXPECT_NEAR(res.normal_force_N, n.fn, 1e-13 * n.fn);
  EXPECT_NEAR(res.force_on_b_N.z(), n.fn, 1e-13 * n.fn);
  EXPECT_NEAR(res.elastic_energy_J, law.normalEnergy_J(radius, kDelta), 1e-13 * res.elastic_energy_J);
  EXPECT_NEAR(poly.elasticForce_N(kDelta, radius), n.f_el, 1e-13 * n.f_el);
  // Tangential: one step of sticking spring v_t dt, its force and energy, opposing the slip.
  const double st = law.tangentialStiffness(law.sqrtRDelta(radius, kDelta));
  EXPECT_NEAR(res.spring_m.x(), 0.01 * dt, 1e-12 * 0.01 * dt);
  EXPECT_NEAR(res.spring_force_N.x(), -st * 0.01 * dt, 1e-12 * st * 0.01 * dt);
  const double us = 0.5 * st * std::pow(0.01 * dt, 2);
  EXPECT_NEAR(res.spring_energy_J, us, 1e-12 * us);
  EXPECT_LT(res.force_on_b_N.x(), 0.0);
  // Torque on the ball about its centre: r x F with r = -R' z.
  const Vec3 r = g.point_m - ball.centre_m;
  EXPECT_NEAR((res.torque_on_b_N_m - r.cross(res.force_on_b_N)).norm(), 0.0, 1e-12);
}

}  // namespace
