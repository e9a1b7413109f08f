// Writing snapshots never changes a run (docs/MODEL.md §10): a free-flight jump is chosen as
// without snapshots, and a frame whose time falls inside the jump is written at the exact flight
// pose of that time. Frames read back with the HDF5 C API.
#include <gtest/gtest.h>

#include <hdf5.h>

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <rocksweep/engine/simulate.hpp>

#include "support/scenes.hpp"
#include "support/temp_dir.hpp"

using namespace rocksweep::engine;
using namespace rocksweep::testing;
using nlohmann::json;

namespace {

// The result without what only says where the output went or how long the run took.
json physics(json r) {
  r.erase("snapshots");
  r["features"].erase("snapshots");
  r["numerics"].erase("wall_time_s");
  return r;
}

// The same scene run without and with snapshots every `every_s`; returns {without, with}.
std::pair<json, json> runBoth(const json& scene, double every_s, const std::filesystem::path& h5) {
  json with = scene;
  with["output"]["snapshots"] = {{"path", h5.string()}, {"every_s", every_s}};
  return {runScene(scene), runScene(with)};
}

struct Frame {
  double time_s = 0.0;
  std::vector<double> position_m, velocity_m_s, orientation_wxyz;  // orientation: polyhedra only
};

std::vector<double> readDoubles(hid_t file, const std::string& path) {
  std::vector<double> v;
  const hid_t set = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (set < 0) return v;
  const hid_t space = H5Dget_space(set);
  v.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  if (!v.empty()) H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(space);
  H5Dclose(set);
  return v;
}

// Every frame of a snapshot file, in order (groups step_000000, step_000001, ...).
std::vector<Frame> readFrames(const std::filesystem::path& h5, bool polyhedra) {
  std::vector<Frame> frames;
  const hid_t file = H5Fopen(h5.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) {
    ADD_FAILURE() << "cannot open " << h5;
    return frames;
  }
  for (std::size_t k = 0;; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "step_%06zu", k);
    if (H5Lexists(file, name, H5P_DEFAULT) <= 0) break;
    Frame f;
    const hid_t attr = H5Aopen_by_name(file, name, "time_s", H5P_DEFAULT, H5P_DEFAULT);
    H5Aread(attr, H5T_NATIVE_DOUBLE, &f.time_s);
    H5Aclose(attr);
    const std::string g = std::string(name) + (polyhedra ? "/polyhedra/" : "/");
    f.position_m = readDoubles(file, g + "position_m");
    f.velocity_m_s = readDoubles(file, g + "velocity_m_s");
    if (polyhedra) f.orientation_wxyz = readDoubles(file, g + "orientation_wxyz");
    frames.push_back(std::move(f));
  }
  H5Fclose(file);
  return frames;
}

// A small rockfall run with breakage: the block breaks at the first impact and its fragments fly
// apart and land again, in free-flight jumps that hold many snapshot times at 2 ms.
json breakageScene() {
  json s = json::parse(R"({
    "block": {"diameter_m": 0.5},
    "drop_height_m": 5,
    "breakage": {"d_ref_m": 0.005, "e_min_ref_J_kg": 100, "selection_S_kg_J": 0.002, "t10_max_pct": 47.5,
                 "d_min_fraction": 0.2, "laguerre_iterations": 5},
    "numerics": {"stiffness_scale": 0.1, "dt_fraction": 0.1, "end_time_s": 0.6},
    "output": {"particles": true},
    "seed": 3
  })");
  s["materials"]["rock"] = rockMaterial({{"restitution", 0.5}, {"friction", 0.5}, {"rolling_friction", 0.2}});
  return s;
}

}  // namespace

TEST(SnapshotFlight, BreakageRunIsBitIdenticalWithAndWithoutSnapshots) {
  const rocksweep::testing::TempDir tmp;
  const auto [plain, snap] = runBoth(breakageScene(), 0.002, tmp / "run.h5");
  ASSERT_EQ(plain.at("status"), "ok") << plain.value("failure", "");
  ASSERT_GE(plain.at("breakage_events").get<int>(), 1);
  // The premise: the run jumps after the breakage, for long against the snapshot interval.
  ASSERT_GE(plain.at("numerics").at("ballistic_jumps").get<int>(), 1);
  ASSERT_GT(plain.at("numerics").at("ballistic_time_s").get<double>(), 0.01);
  EXPECT_EQ(physics(plain).dump(), physics(snap).dump());
  const std::vector<Frame> frames = readFrames(tmp / "run.h5", false);
  EXPECT_GE(frames.size(), static_cast<std::size_t>(plain.at("numerics").at("simulated_time_s").get<double>() / 0.002));
}

TEST(SnapshotFlight, TumblingBoxIsBitIdenticalWithAndWithoutSnapshots) {
  const rocksweep::testing::TempDir tmp;
  json s;
  s["materials"]["rock"] = rock(0.5, 0.5);
  s["gravity_m_s2"] = 9.81;
  json box = {{"position_m", {0.0, 0.0, 1.5}},
              {"shape", {{"type", "box"}, {"size_m", {0.4, 0.6, 1.0}}}},
              {"orientation", {std::cos(0.3), std::sin(0.3) * 0.6, std::sin(0.3) * 0.8, 0.0}},
              {"velocity_m_s", {0.5, 0.0, 1.0}},
              {"angular_velocity_rad_s", {2.0, -3.0, 1.0}}};
  s["particles"] = json::array({box});
  s["numerics"] = {{"end_time_s", 1.2}};
  s["output"] = {{"particles", true}};
  const auto [plain, snap] = runBoth(s, 0.01, tmp / "box.h5");
  ASSERT_EQ(plain.at("status"), "ok") << plain.value("failure", "");
  ASSERT_GE(plain.at("numerics").at("ground_impacts").get<int>(), 1);
  ASSERT_GE(plain.at("numerics").at("ballistic_jumps").get<int>(), 1);
  ASSERT_GT(plain.at("numerics").at("ballistic_time_s").get<double>(), 0.1);
  EXPECT_EQ(physics(plain).dump(), physics(snap).dump());
  // Inside the first jump (before the box can reach the ground) every frame shows a unit
  // quaternion and the centre on its parabola.
  const std::vector<Frame> frames = readFrames(tmp / "box.h5", true);
  ASSERT_GE(frames.size(), 10u);
  const double g = 9.81;
  for (std::size_t k = 1; k < 10; ++k) {
    const Frame& f = frames[k];
    ASSERT_EQ(f.position_m.size(), 3u);
    ASSERT_EQ(f.orientation_wxyz.size(), 4u);
    const double t = f.time_s;
    EXPECT_NEAR(f.position_m[0], 0.5 * t, 1e-12);
    EXPECT_NEAR(f.position_m[2], 1.5 + t - 0.5 * g * t * t, 1e-12);
    EXPECT_NEAR(f.velocity_m_s[2], 1.0 - g * t, 1e-12);
    const Eigen::Vector4d q(f.orientation_wxyz.data());
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    if (k > 1) {  // it turns between frames
      const Eigen::Vector4d q0(frames[k - 1].orientation_wxyz.data());
      EXPECT_GT((q - q0).norm(), 1e-3);
    }
  }
}

TEST(SnapshotFlight, FrameInsideAJumpIsOnTheParabolaAtTheGridTime) {
  const rocksweep::testing::TempDir tmp;
  json s;
  s["materials"]["rock"] = rock();
  s["gravity_m_s2"] = 9.81;
  const double x0 = 0.2, z0 = 4.0, vx = 1.5, vy = -0.5, vz = 2.0, r = 0.1, g = 9.81;
  s["particles"] = json::array({particle(x0, 0.0, z0, r, vx, vy, vz)});
  s["numerics"] = {{"end_time_s", 0.5}};
  const double every = 0.01;
  const auto [plain, snap] = runBoth(s, every, tmp / "ball.h5");
  ASSERT_EQ(plain.at("status"), "ok");
  // Ballistic all the way to the end time: one jump (the ground is ~1.3 s away).
  ASSERT_EQ(plain.at("numerics").at("ballistic_jumps").get<int>(), 1);
  EXPECT_EQ(physics(plain).dump(), physics(snap).dump());
  const std::vector<Frame> frames = readFrames(tmp / "ball.h5", false);
  // The first frame at 0, one per grid time within the jump, the final state at the end.
  ASSERT_GE(frames.size(), 45u);
  EXPECT_EQ(frames.front().time_s, 0.0);
  for (std::size_t k = 1; k + 1 < frames.size(); ++k) {
    const Frame& f = frames[k];
    const double t = static_cast<double>(k) * every;
    EXPECT_NEAR(f.time_s, t, 1e-12 * t) << "frame " << k;
    ASSERT_EQ(f.position_m.size(), 3u);
    const double want[3] = {x0 + vx * t, vy * t, z0 + vz * t - 0.5 * g * t * t};
    const double want_v[3] = {vx, vy, vz - g * t};
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(f.position_m[static_cast<std::size_t>(a)], want[a], 1e-12 * std::abs(want[a]) + 1e-15) << "frame " << k;
      EXPECT_NEAR(f.velocity_m_s[static_cast<std::size_t>(a)], want_v[a], 1e-12 * std::abs(want_v[a]) + 1e-15) << "frame " << k;
    }
  }
}
