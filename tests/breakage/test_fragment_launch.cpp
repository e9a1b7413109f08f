// Fragment launch and shape (issue 29, fragment_launch.cpp): the statistics on fragments of known
// velocity against hand-computed values, the equivalent box of a box, and the result keys of a
// breaking rockfall against the statistics recomputed from its own fragment list.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <nlohmann/json.hpp>

#include <rocksweep/engine/breakage/fragment_launch.hpp>
#include <rocksweep/engine/shape/convex_polyhedron.hpp>
#include <rocksweep/engine/simulate.hpp>

#include "support/scenes.hpp"

using nlohmann::json;
using namespace rocksweep::engine;
using namespace rocksweep::engine::breakage;

namespace {

const Eigen::Vector3d kUp(0, 0, 1), kForward(1, 0, 0);

LaunchedFragment fragment(double mass, const Eigen::Vector3d& v) {
  LaunchedFragment f;
  f.mass_kg = mass;
  f.velocity_m_s = v;
  f.free = true;
  f.first_impact = true;
  return f;
}

double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

}  // namespace

TEST(FragmentLaunch, DirectionOfAVelocity) {
  const LaunchDirection up = launchDirection({0, 0, 2}, kUp, kForward);
  EXPECT_DOUBLE_EQ(up.angle_from_normal_deg, 0.0);
  EXPECT_TRUE(std::isnan(up.azimuth_deg));  // straight up has no azimuth
  const LaunchDirection back_left = launchDirection({-1, 1, std::sqrt(2.0)}, kUp, kForward);
  EXPECT_NEAR(back_left.angle_from_normal_deg, 45.0, 1e-12);
  EXPECT_NEAR(back_left.azimuth_deg, 135.0, 1e-12);                                   // counter-clockwise seen from above
  EXPECT_NEAR(launchDirection({-3, 0, 0}, kUp, kForward).azimuth_deg, 180.0, 1e-12);  // (-180, 180]
  EXPECT_NEAR(launchDirection({0, -1, -1}, kUp, kForward).angle_from_normal_deg, 135.0, 1e-12);
  EXPECT_TRUE(std::isnan(launchDirection({0, 0, 0}, kUp, kForward).angle_from_normal_deg));
}

TEST(FragmentLaunch, WeightedQuantileIsTheStepAtTheMassShare) {
  // Cumulative masses 1, 3, 10 of 10 at values 1, 2, 3: half the mass is reached at 3.
  EXPECT_DOUBLE_EQ(weightedQuantile({{3.0, 7.0}, {1.0, 1.0}, {2.0, 2.0}}, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(weightedQuantile({{3.0, 7.0}, {1.0, 1.0}, {2.0, 2.0}}, 0.3), 2.0);
  EXPECT_DOUBLE_EQ(weightedQuantile({{3.0, 7.0}, {1.0, 1.0}, {2.0, 2.0}}, 0.1), 1.0);
}

TEST(FragmentLaunch, StatisticsOfFragmentsWithKnownVelocities) {
  // Impact 10 m/s. Four fragments: 6 kg straight up at 5 m/s, 2 kg at 30 degrees from the normal
  // forward at 4 m/s, 1 kg at 60 degrees sideways (+y) at 8 m/s, 1 kg at rest.
  const double s30 = std::sin(std::numbers::pi / 6), c30 = std::cos(std::numbers::pi / 6);
  const std::vector<LaunchedFragment> set = {fragment(6.0, {0, 0, 5}), fragment(2.0, {4 * s30, 0, 4 * c30}),
                                             fragment(1.0, {0, 8 * c30, 8 * s30}), fragment(1.0, {0, 0, 0})};
  const json j = launchStatistics(set, 20.0, 10.0, kUp, kForward);
  EXPECT_EQ(j.at("count"), 4);
  EXPECT_DOUBLE_EQ(j.at("mass_kg").get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(j.at("mass_fraction_of_block").get<double>(), 0.5);
  EXPECT_EQ(j.at("at_rest_count"), 1);
  // Speed ratio: mass-weighted mean (6*0.5 + 2*0.4 + 1*0.8 + 0) / 10 = 0.46; sorted 0 (1 kg), 0.4
  // (2 kg), 0.5 (6 kg), 0.8 (1 kg): half the mass is reached at 0.5, 90 % at 0.5 too, max 0.8.
  const json& r = j.at("speed_ratio");
  EXPECT_NEAR(r.at("mean").get<double>(), 0.46, 1e-12);
  EXPECT_NEAR(r.at("median").get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(r.at("p90").get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(r.at("max").get<double>(), 0.8, 1e-12);
  EXPECT_NEAR(j.at("speed_m_s").at("mean").get<double>(), 4.6, 1e-12);
  // Angles of the 9 kg that move: 0 (6 kg), 30 (2 kg), 60 (1 kg), cumulative 6, 8, 9 kg: median 0,
  // p90 60 (8 kg < 8.1 kg).
  const json& a = j.at("angle_from_normal_deg");
  EXPECT_NEAR(a.at("mean").get<double>(), (2 * 30.0 + 60.0) / 9.0, 1e-9);
  EXPECT_NEAR(a.at("median").get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(a.at("p90").get<double>(), 60.0, 1e-9);
  EXPECT_NEAR(a.at("max").get<double>(), 60.0, 1e-9);
  EXPECT_NEAR(j.at("cone_about_normal_half_angle_90_deg").get<double>(), 60.0, 1e-9);
  // Mean direction: sum m u = 6 (0, 0, 1) + 2 (s30, 0, c30) + 1 (0, c30, s30).
  const Eigen::Vector3d sum(2 * s30, c30, 6 + 2 * c30 + s30);
  const Eigen::Vector3d u = sum.normalized();
  const json& md = j.at("mean_direction");
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(md.at("unit_vector")[k].get<double>(), u[k], 1e-12);
  EXPECT_NEAR(md.at("resultant_length").get<double>(), sum.norm() / 9.0, 1e-12);
  EXPECT_NEAR(md.at("angle_from_normal_deg").get<double>(), deg(std::acos(u.z())), 1e-9);
  EXPECT_NEAR(md.at("azimuth_deg").get<double>(), deg(std::atan2(u.y(), u.x())), 1e-9);
  // The 90 % cone about the mean direction: the angles to u sorted by value, the step at 8.1 kg.
  std::vector<std::pair<double, double>> off;
  for (const auto& f : set)
    if (f.velocity_m_s.norm() > 0) off.emplace_back(deg(std::acos(u.dot(f.velocity_m_s.normalized()))), f.mass_kg);
  EXPECT_NEAR(j.at("cone_half_angle_90_deg").get<double>(), weightedQuantile(off, 0.9), 1e-9);
  EXPECT_GT(j.at("cone_half_angle_90_deg").get<double>(), off[0].first);  // the 6 kg alone hold 67 %
  // Azimuth: horizontal unit directions weighted by mass: 2 kg at 0 degrees, 1 kg at 90 degrees.
  EXPECT_NEAR(j.at("azimuth").at("mean_deg").get<double>(), deg(std::atan2(1.0, 2.0)), 1e-9);
  EXPECT_NEAR(j.at("azimuth").at("resultant_length").get<double>(), std::sqrt(5.0) / 9.0, 1e-12);
}

TEST(FragmentLaunch, EmptySetAndZeroImpactSpeedGiveNulls) {
  const json none = launchStatistics({}, 1.0, 10.0, kUp, kForward);
  EXPECT_EQ(none.at("count"), 0);
  EXPECT_TRUE(none.at("speed_ratio").is_null());
  EXPECT_TRUE(none.at("cone_half_angle_90_deg").is_null());
  const json still = launchStatistics({fragment(1.0, {0, 0, 1})}, 1.0, 0.0, kUp, kForward);
  EXPECT_TRUE(still.at("speed_ratio").is_null());
  EXPECT_NEAR(still.at("speed_m_s").at("max").get<double>(), 1.0, 1e-15);
}

TEST(FragmentShape, PrincipalDimensionsOfABoxAreItsEdges) {
  const double rho = 2700.0;
  const auto box = shape::ConvexPolyhedron::box({0.2, 0.5, 0.3});
  const double m = rho * box.volume_m3();
  const Eigen::Vector3d abc = equivalentBoxDimensions_m(rho * box.principalInertiaPerDensity_m5(), m);
  EXPECT_NEAR(abc[0], 0.5, 1e-12);
  EXPECT_NEAR(abc[1], 0.3, 1e-12);
  EXPECT_NEAR(abc[2], 0.2, 1e-12);
  // A cube of edge 0.1: three equal edges.
  const auto cube = shape::ConvexPolyhedron::box({0.1, 0.1, 0.1});
  const Eigen::Vector3d e = equivalentBoxDimensions_m(rho * cube.principalInertiaPerDensity_m5(), rho * cube.volume_m3());
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(e[k], 0.1, 1e-12);
}

namespace {

json smallRockfall(double height_m, const json& block) {
  json scene = json::parse(R"({"numerics": {"stiffness_scale": 0.1, "dt_fraction": 0.1, "end_time_s": 0.1},
                               "output": {"particles": false}, "seed": 5})");
  scene["block"] = block;
  scene["drop_height_m"] = height_m;
  scene["materials"]["rock"] = rocksweep::testing::rock();
  scene["breakage"] = rocksweep::testing::table2Breakage({{"d_min_fraction", 0.1}});
  return scene;
}

}  // namespace

TEST(FragmentLaunch, ResultKeysOfABreakingRockfallAgreeWithItsFragments) {
  const json r = runScene(smallRockfall(5.0, {{"diameter_m", 0.2}, {"impact_angle_deg", 20.0}}));
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  ASSERT_GE(r.at("breakage_events").get<int>(), 1);
  const json& l = r.at("launch");
  const double v0 = r.at("rockfall").at("impact_speed_m_s").get<double>();
  EXPECT_NEAR(l.at("impact_speed_m_s").get<double>(), v0, 1e-12 * v0);
  EXPECT_NEAR(l.at("azimuth_reference")[0].get<double>(), 1.0, 1e-15);  // the block came in along +x
  std::vector<LaunchedFragment> first, all;
  double max_launch = 0.0;
  for (const json& f : r.at("fragments")) {
    EXPECT_EQ(f.at("shape"), "sphere");
    if (f.at("generation").get<int>() == 0) continue;
    const auto& v = f.at("launch_velocity_m_s");
    const Eigen::Vector3d vel(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
    EXPECT_NEAR(f.at("launch_speed_ratio").get<double>(), vel.norm() / v0, 1e-12);
    const LaunchDirection d = launchDirection(vel, kUp, kForward);
    EXPECT_NEAR(f.at("launch_angle_from_normal_deg").get<double>(), d.angle_from_normal_deg, 1e-12);
    LaunchedFragment lf = fragment(f.at("mass_kg").get<double>(), vel);
    lf.free = f.at("launch_free").get<bool>();
    lf.first_impact = f.at("first_impact").get<bool>();
    all.push_back(lf);
    if (lf.first_impact) first.push_back(lf);
    max_launch = std::max(max_launch, vel.norm());
  }
  ASSERT_FALSE(first.empty());
  const double block_mass = r.at("rockfall").at("block_mass_kg").get<double>();
  for (const auto& [key, set] : {std::pair{"first_impact", first}, std::pair{"all", all}}) {
    json expected = launchStatistics(set, block_mass, v0, kUp, kForward);
    json got = l.at(key);
    got.erase("energy_split");
    EXPECT_EQ(got.at("count"), expected.at("count")) << key;
    EXPECT_NEAR(got.at("speed_ratio").at("mean").get<double>(), expected.at("speed_ratio").at("mean").get<double>(), 1e-12);
    EXPECT_NEAR(got.at("cone_half_angle_90_deg").get<double>(), expected.at("cone_half_angle_90_deg").get<double>(), 1e-9);
  }
  // The running maximum is at least every launch speed; the energy split is a partition.
  EXPECT_GE(l.at("max_fragment_speed_m_s").get<double>(), max_launch);
  const json& e = l.at("all").at("energy_split");
  const double parts = e.at("fracture_J").get<double>() + e.at("fines_and_release_J").get<double>() +
                       e.at("dissipated_J").get<double>() + e.at("stored_J").get<double>();
  EXPECT_DOUBLE_EQ(parts, e.at("reference_J").get<double>());
  EXPECT_NEAR(e.at("reference_J").get<double>(), r.at("energy").at("initial_J").get<double>(),
              1e-9 * r.at("energy").at("initial_J").get<double>());
  EXPECT_NEAR(e.at("fracture_J").get<double>(), r.at("energy").at("breakage_by_cause_J").at("fracture").get<double>(), 1e-9);
}

TEST(FragmentLaunch, AnUnbrokenBlockWritesNoLaunchKeys) {
  const json r = runScene(smallRockfall(0.05, {{"diameter_m", 0.2}}));
  ASSERT_EQ(r.at("status"), "ok");
  ASSERT_EQ(r.at("breakage_events"), 0);
  EXPECT_FALSE(r.contains("launch"));
  for (const json& f : r.at("fragments")) EXPECT_EQ(f.size(), 3u) << f.dump();  // volume, mass, diameter only
}
