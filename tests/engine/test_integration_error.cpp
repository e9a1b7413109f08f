// The time integration's own energy error in the contacts' normal springs, booked as
// energy.integration_J (contact_law.hpp normalSpringError_J, docs/MODEL.md §10; a polyhedron's
// ground contact per Hertz point, docs/POLYHEDRA.md §11): what the ledger lost on a bouncing block
// (issue 25 item 4) is this, and once it is booked the books close.
#include <rocksweep/engine/simulate.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/scenes.hpp"

using namespace rocksweep::engine;
using namespace rocksweep::testing;
using nlohmann::json;

namespace {

json bouncingBlock(double dt_fraction, const json& block = {{"diameter_m", 1.0}}) {
  json s;
  s["materials"]["rock"] = rock(0.5);
  s["block"] = block;
  s["drop_height_m"] = 10.0;
  s["numerics"] = {{"dt_fraction", dt_fraction}};
  return s;
}

// No gravity, no ground: two 0.4 x 0.5 x 0.6 m boxes meet face on face at 10 m/s, off-centre by
// 5 cm and 2 cm across the line of approach, until 0.3 s; with `spin`, the first tilted and both
// spinning.
json boxesMeeting(double e, double mu, bool spin = false) {
  json s;
  s["materials"]["rock"] = rock(e, mu);
  s["ground"] = {{"type", "none"}};
  s["gravity_m_s2"] = 0.0;
  const Eigen::Vector3d size(0.4, 0.5, 0.6);
  json a = boxParticle(size, Eigen::Vector3d(-0.5, 0.0, 0.0)), b = boxParticle(size, Eigen::Vector3d(0.5, 0.05, 0.02));
  a["velocity_m_s"] = {5.0, 0.3, 0.0};
  b["velocity_m_s"] = {-5.0, 0.0, 0.0};
  if (spin) {
    a["orientation"] = {0.939227847276016, 0.16561121050749114, 0.29613740272754274, -0.05221701409779435};
    a["angular_velocity_rad_s"] = {3.0, 0.0, -2.0};
    b["angular_velocity_rad_s"] = {0.0, 4.0, 0.0};
  }
  s["particles"] = {a, b};
  s["numerics"] = {{"end_time_s", 0.3}, {"dt_fraction", 0.2}};
  return s;
}

double share(const json& r, const char* key) {
  const json& e = r.at("energy");
  return e.at(key).get<double>() / e.at("initial_J").get<double>();
}

}  // namespace

TEST(IntegrationError, ABouncingBlockClosesItsBooksOnceTheIntegrationErrorIsBooked) {
  // A 1 m block from 10 m, e = 0.5, no breakage, until it rests: about 20 steps per impact at
  // dt_fraction 0.2. Unbooked, the books ended 0.34 % short (engine 0.10.0-0.12.0).
  const json coarse = runScene(bouncingBlock(0.2));
  const json fine = runScene(bouncingBlock(0.1));
  for (const json* r : {&coarse, &fine}) {
    ASSERT_EQ(r->at("status"), "ok");
    EXPECT_LT(std::abs(r->at("energy").at("unbooked_error").get<double>()), 1e-6);  // measured 1.6e-9
    // balance_error still counts the integration error (a diverging run fails on it).
    EXPECT_NEAR(r->at("energy").at("balance_error").get<double>(), share(*r, "integration_J"), 1e-6);
  }
  const double lost = share(coarse, "integration_J");
  EXPECT_GT(lost, 2e-3);
  EXPECT_LT(lost, 5e-3);
  // Second order: half the step, a quarter of the error (measured 3.8x).
  const double ratio = lost / share(fine, "integration_J");
  EXPECT_GT(ratio, 3.0);
  EXPECT_LT(ratio, 5.0);
}

TEST(IntegrationError, AnObliqueCollisionWithSpinBooksNearlyAllOfItsLoss) {
  // Two spheres meet off-centre, one spinning: the normal spring's error is booked; the
  // tangential forces' trapezoid takes the step's end geometry for both ends, so ~1e-5 is left.
  json s = spinningPairScene(0.1);
  s["numerics"] = {{"end_time_s", 0.05}, {"dt_fraction", 0.2}};
  const json r = runScene(s);
  ASSERT_EQ(r.at("status"), "ok");
  const double lost = share(r, "integration_J");
  EXPECT_GT(lost, 1e-3);                                                                // measured 2.0e-3
  EXPECT_LT(std::abs(r.at("energy").at("unbooked_error").get<double>()), 0.05 * lost);  // measured 1.6e-5
}

TEST(IntegrationError, ACubeLandingFlatClosesItsBooksOnceItsHertzPointsAreBooked) {
  // A 1 m cube from 10 m, landing on a face (four Hertz points at once), e = 0.5, until it rests.
  // Unbooked, the books ended 0.80 % short at dt_fraction 0.2 (engines 0.10.0-0.15.0).
  const json cube = {{"shape", {{"type", "box"}, {"size_m", {1.0, 1.0, 1.0}}}}};
  const json coarse = runScene(bouncingBlock(0.2, cube));
  const json fine = runScene(bouncingBlock(0.1, cube));
  for (const json* r : {&coarse, &fine}) {
    ASSERT_EQ(r->at("status"), "ok");
    EXPECT_LT(std::abs(r->at("energy").at("unbooked_error").get<double>()), 1e-4);  // measured 9.5e-6, 5e-6
  }
  const double lost = share(coarse, "integration_J");
  EXPECT_GT(lost, 4e-3);  // measured 8.05e-3
  const double ratio = lost / share(fine, "integration_J");
  EXPECT_GT(ratio, 3.0);  // measured 3.9
  EXPECT_LT(ratio, 5.0);
}

TEST(IntegrationError, ATumblingCubeClosesItsBooks) {
  // Tilted and spinning, it lands on a corner and an edge and rocks. Each force's half of the
  // trapezoid at the last evaluation's end takes that end's lever arms and spin (left out, 5 % of
  // the loss stayed unbooked).
  const double a = 20.0 * std::numbers::pi / 180.0, b = 35.0 * std::numbers::pi / 180.0;
  const json cube = {{"shape", {{"type", "box"}, {"size_m", {1.0, 1.0, 1.0}}}},
                     {"orientation",
                      {std::cos(a / 2) * std::cos(b / 2), std::sin(a / 2) * std::cos(b / 2), std::cos(a / 2) * std::sin(b / 2),
                       -std::sin(a / 2) * std::sin(b / 2)}},
                     {"angular_velocity_rad_s", {1.0, -2.0, 0.5}}};
  const json r = runScene(bouncingBlock(0.1, cube));
  ASSERT_EQ(r.at("status"), "ok");
  const double lost = share(r, "integration_J");
  EXPECT_GT(lost, 3e-4);                                                         // measured 7.15e-4
  EXPECT_LT(std::abs(r.at("energy").at("unbooked_error").get<double>()), 1e-5);  // measured 1.7e-7
}

TEST(IntegrationError, TwoBoxesMeetingBookTheirPairSpringsError) {
  // The pair's elastic force and torques, trapezoid over the drift and the turns, against its
  // energy change. Elastic and frictionless, the integrator gained 0.16 % of the energy, all of it
  // unbooked on 0.15.0; damped and with friction, 0.87 % lost; the same with spin, 0.22 %.
  const json elastic = runScene(boxesMeeting(1.0, 0.0));
  ASSERT_EQ(elastic.at("status"), "ok");
  const double created = -share(elastic, "integration_J");
  EXPECT_GT(created, 5e-4);                                                            // measured 1.6e-3
  EXPECT_LT(std::abs(elastic.at("energy").at("unbooked_error").get<double>()), 1e-8);  // measured 9e-11
  const json damped = runScene(boxesMeeting(0.5, 0.5));
  ASSERT_EQ(damped.at("status"), "ok");
  const double lost = share(damped, "integration_J");
  EXPECT_GT(lost, 2e-3);                                                              // measured 8.7e-3
  EXPECT_LT(std::abs(damped.at("energy").at("unbooked_error").get<double>()), 1e-8);  // measured 3e-14
  // Spinning: the damping and friction trapezoids take each end's own lever arms and spin (with
  // the new end's for both, 15 % of the loss stayed unbooked: -3.8e-4).
  const json spinning = runScene(boxesMeeting(0.5, 0.5, true));
  ASSERT_EQ(spinning.at("status"), "ok");
  EXPECT_GT(share(spinning, "integration_J"), 1e-3);                                    // measured 2.1e-3
  EXPECT_LT(std::abs(spinning.at("energy").at("unbooked_error").get<double>()), 1e-7);  // measured 7e-10
}
