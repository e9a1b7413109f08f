// Regression: fragments inserted inside another body (overlaps of several radii after breakage).
// A proxy pushed out of one obstacle could end inside another obstacle or below the ground and was
// then kept as a tiny sphere at that spot; the next step failed with "overlap exceeded 0.2 of the
// smaller radius (max 1.47 / 7.1)".
#include <gtest/gtest.h>

#include <fstream>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include <rocksweep/engine/breakage/fragment_placement.hpp>
#include <rocksweep/engine/simulate.hpp>

namespace {

using rocksweep::engine::breakage::PlacementOptions;
using rocksweep::engine::breakage::placeProxies;
using rocksweep::engine::breakage::ProxyPlacement;
using rocksweep::engine::breakage::SphereObstacle;

void expectNoOverlap(const ProxyPlacement& p, const std::vector<double>& r_eq, const std::vector<SphereObstacle>& obs,
                     std::optional<double> ground_z) {
  for (std::size_t i = 0; i < p.radius_m.size(); ++i) {
    EXPECT_GT(p.radius_m[i], 0.0);
    EXPECT_LE(p.radius_m[i], r_eq[i]);
    if (ground_z) {
      EXPECT_GE(p.position_m[i].z() - p.radius_m[i], *ground_z - 1e-12) << "proxy " << i << " in the ground";
    }
    for (const SphereObstacle& o : obs) {
      EXPECT_GE((p.position_m[i] - o.center_m).norm(), o.radius_m + p.radius_m[i] - 1e-12) << "proxy " << i << " in an obstacle";
    }
  }
}

TEST(OverlapRegression, PushOutOfOneObstacleDoesNotEndInAnother) {
  // Two neighbours 1 cm apart; the centroid sits in the right one. Pushing it out to a clearance of
  // 0.5 r_eq = 1 cm puts it on the left one's surface (and back): there is no room in the gap.
  const std::vector<SphereObstacle> obs{{{-0.055, 0.0, 0.5}, 0.05}, {{0.055, 0.0, 0.5}, 0.05}};
  const std::vector<Eigen::Vector3d> c{{0.04, 0.0, 0.5}};
  const std::vector<double> r_eq{0.02};
  PlacementOptions opt;
  opt.container = SphereObstacle{{0.0, 0.0, 0.6}, 0.1};  // the parent sat above the gap
  const ProxyPlacement p = placeProxies(c, r_eq, obs, std::nullopt, opt);
  expectNoOverlap(p, r_eq, obs, std::nullopt);
}

TEST(OverlapRegression, PushOutOfAnObstacleDoesNotEndBelowTheGround) {
  // A neighbour resting on the ground; the centroid is below the ground next to it. Lifted above
  // the ground it is inside the neighbour, whose push-out sends it down into the ground again.
  const std::vector<SphereObstacle> obs{{{0.0, 0.0, 0.04}, 0.05}};
  const std::vector<Eigen::Vector3d> c{{0.01, 0.0, -0.005}};
  const std::vector<double> r_eq{0.02};
  PlacementOptions opt;
  opt.container = SphereObstacle{{0.08, 0.0, 0.05}, 0.05};
  const ProxyPlacement p = placeProxies(c, r_eq, obs, 0.0, opt);
  expectNoOverlap(p, r_eq, obs, 0.0);
}

TEST(OverlapRegression, RockfallReproducerAtSmallStepRunsWithoutOverlapFailure) {
  // docs/numerics/repro_dt0.05_overlap_seed1.json: 1 m block from 10 m, dt_fraction 0.05; a cascade
  // fragment was inserted inside a first-generation fragment at t = 0.039 s (overlap 1.47).
  std::ifstream in(std::string(ROCKSWEEP_SOURCE_DIR) + "/docs/numerics/repro_dt0.05_overlap_seed1.json");
  ASSERT_TRUE(in.good());
  nlohmann::json scene = nlohmann::json::parse(in);
  scene["numerics"]["end_time_s"] = 0.05;  // the failure was at 0.039 s
  const nlohmann::json r = rocksweep::engine::runScene(scene);
  EXPECT_EQ(r.at("status").get<std::string>(), "ok") << r.value("failure", std::string{});
  EXPECT_LT(r.at("numerics").at("max_overlap_fraction").get<double>(), 0.2);
  EXPECT_GE(r.at("breakage_events").get<std::size_t>(), 1u);
}

}  // namespace

namespace {
TEST(OverlapRegression, FieldScaleCaseIRunsWithProxiesOfTrueSize) {
  // docs/numerics/repro_field_case_I_overlap.json: Table 3 case I (0.5 m3 from 16.5 m) at
  // d_min = 2.5 % of the block. In engine 0.2.0 it failed at t = 3.7 ms: a proxy shrunk to 0.06 of
  // its equal-volume radius (mass 75 g, radius 1 mm) was driven through its neighbours.
  std::ifstream in(std::string(ROCKSWEEP_SOURCE_DIR) + "/docs/numerics/repro_field_case_I_overlap.json");
  ASSERT_TRUE(in.good());
  nlohmann::json scene = nlohmann::json::parse(in);
  scene["numerics"]["end_time_s"] = 0.02;  // the impact and the cascade; keeps the test short
  const nlohmann::json r = rocksweep::engine::runScene(scene);
  EXPECT_EQ(r.at("status").get<std::string>(), "ok") << r.value("failure", std::string{});
  EXPECT_LT(r.at("numerics").at("max_overlap_fraction").get<double>(), 0.2);
  EXPECT_GE(r.at("breakage").at("min_proxy_radius_fraction").get<double>(), 0.5 * (1 - 1e-6));
  EXPECT_GE(r.at("breakage_events").get<std::size_t>(), 1u);
  EXPECT_LE(r.at("breakage").at("mass_balance_error").get<double>(), 1e-12);
  EXPECT_EQ(r.at("breakage").at("audit_corrections").get<int>(), 0);
}
}  // namespace
