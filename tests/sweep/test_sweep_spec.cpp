#include <rocksweep/sweep/sweep_spec.hpp>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/engine/version.hpp>
#include <rocksweep/sweep/job_id.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "support/sweep_plans.hpp"

using nlohmann::json;
using rocksweep::common::InputError;
using namespace rocksweep::sweep;

namespace {

json rockfallSpec() {
  json spec = json::parse(R"({
    "name": "t",
    "base_scene": {
      "block": {"diameter_m": 1}, "drop_height_m": 10
    },
    "parameters": [
      {"path": "block.diameter_m", "values": [0.5, 1, 2, 4]},
      {"path": "drop_height_m", "values": [5, 10, 20, 50, 100, 200]}
    ],
    "replicates": 2,
    "derived": {"froude": "2 * drop_height_m / block_diameter_m"},
    "constraints": [{"quantity": "froude", "min": 2.5, "max": 100}]
  })");
  spec["base_scene"]["materials"]["rock"] = rocksweep::testing::rockMaterial();
  spec["base_scene"]["breakage"] = rocksweep::testing::table2Breakage({{"d_min_fraction", 0.2}});
  return spec;
}

std::string errorPath(const json& spec) {
  try {
    planSweep(spec, ".");
  } catch (const InputError& e) {
    return e.jsonPath();
  }
  return "(no error)";
}

}  // namespace

TEST(SweepSpec, GridWithFroudeConstraint) {
  const auto plan = planSweep(rockfallSpec(), ".");
  EXPECT_EQ(plan.grid_jobs, 48u);
  // Fr = 2H/d in [2.5, 100]: d=0.5 keeps H<=25 (3), d=1 H<=50 (4), d=2 H<=100 (5), d=4 all (6).
  EXPECT_EQ(plan.jobs.size(), 2u * (3 + 4 + 5 + 6));
  for (const auto& j : plan.jobs) {
    const double fr = j.derived["froude"].get<double>();
    EXPECT_GE(fr, 2.5);
    EXPECT_LE(fr, 100);
    EXPECT_DOUBLE_EQ(fr, 2 * j.params["drop_height_m"].get<double>() / j.params["block.diameter_m"].get<double>());
    EXPECT_EQ(j.scene["seed"].get<std::uint64_t>(), j.seed);
    EXPECT_EQ(j.job_id, jobId(j.scene, rocksweep::engine::kModelVersion));
    EXPECT_EQ(j.scene_json, j.scene.dump());
  }
  EXPECT_EQ(plan.jobs[0].params.dump(), R"({"block.diameter_m":0.5,"drop_height_m":5,"replicate":0})");
  EXPECT_EQ(plan.jobs[1].params["replicate"], 1);
  EXPECT_NE(plan.jobs[0].seed, plan.jobs[1].seed);
}

TEST(SweepSpec, SameJobInTwoSpecsHasOneId) {
  auto a = rockfallSpec();
  auto b = rockfallSpec();
  b["name"] = "other";
  b["parameters"][1]["values"] = json::array({10.0, 5.0});  // different order, 1.0-style numbers
  b["derived"]["energy"] = "9.81 * drop_height_m";
  std::set<std::string> ids_a;
  for (const auto& j : planSweep(a, ".").jobs) ids_a.insert(j.job_id);
  for (const auto& j : planSweep(b, ".").jobs) EXPECT_TRUE(ids_a.count(j.job_id)) << j.params.dump();
}

// The parameter set's name labels the charts; it is no part of any scene, so naming (or renaming)
// the set of an existing spec changes no job id and reruns nothing. Checked on the shipped
// examples, which name their set, against the same specs without the name.
TEST(SweepSpec, ParameterSetNameChangesNoJobId) {
  for (const char* file : {"smoke.json", "default.json"}) {
    const auto path = std::filesystem::path(ROCKSWEEP_SOURCE_DIR) / "schemas" / "examples" / file;
    auto named = json::parse(std::ifstream(path));
    ASSERT_TRUE(named.contains("parameter_set")) << file << " should name its parameter set";
    auto unnamed = named;
    unnamed.erase("parameter_set");
    auto renamed = named;
    renamed["parameter_set"] = "another name";
    const auto a = planSweep(named, path.parent_path());
    const auto b = planSweep(unnamed, path.parent_path());
    const auto c = planSweep(renamed, path.parent_path());
    ASSERT_EQ(a.jobs.size(), b.jobs.size()) << file;
    ASSERT_EQ(a.jobs.size(), c.jobs.size()) << file;
    for (std::size_t i = 0; i < a.jobs.size(); ++i) {
      EXPECT_EQ(a.jobs[i].job_id, b.jobs[i].job_id) << file << " job " << i;
      EXPECT_EQ(a.jobs[i].job_id, c.jobs[i].job_id) << file << " job " << i;
      EXPECT_EQ(a.jobs[i].seed, b.jobs[i].seed) << file << " job " << i;
      EXPECT_EQ(a.jobs[i].scene_json.find("parameter_set"), std::string::npos);
    }
    // The stored spec keeps the name (the charts read it from there), so its hash differs.
    EXPECT_EQ(a.spec["parameter_set"], named["parameter_set"]);
    EXPECT_NE(a.spec_hash, b.spec_hash) << file;
  }
  auto bad = rockfallSpec();
  bad["parameter_set"] = "";
  EXPECT_EQ(errorPath(bad), "$.parameter_set");
}

TEST(SweepSpec, ZipRangeAndSeeds) {
  auto s = rockfallSpec();
  s.erase("constraints");
  s.erase("replicates");
  s["parameters"] = json::parse(R"([
    {"zip": [{"path": "block.diameter_m", "values": [1, 2, 3]},
             {"path": "drop_height_m", "range": {"start": 10, "stop": 1000, "num": 3, "scale": "log"}}]},
    {"path": "materials.rock.restitution", "range": {"start": 0.2, "stop": 0.8, "num": 4}}
  ])");
  s["seeds"] = json::array({7, 8});
  const auto plan = planSweep(s, ".");
  ASSERT_EQ(plan.jobs.size(), 3u * 4u * 2u);
  EXPECT_EQ(plan.jobs[0].params["drop_height_m"], 10);
  EXPECT_NEAR(plan.jobs[8].params["drop_height_m"].get<double>(), 100, 1e-9);
  EXPECT_EQ(plan.jobs[16].params["drop_height_m"], 1000);  // end points exact
  EXPECT_EQ(plan.jobs[16].params["block.diameter_m"], 3);
  EXPECT_EQ(plan.jobs[7].params["materials.rock.restitution"], 0.8);
  EXPECT_EQ(plan.jobs[0].seed, 7u);
  EXPECT_EQ(plan.jobs[1].seed, 8u);
  EXPECT_EQ(plan.jobs[1].params["seed"], 8);
}

TEST(SweepSpec, BaseSceneSeedKeptWithoutReplicates) {
  auto s = rockfallSpec();
  s.erase("replicates");
  s["base_scene"]["seed"] = 42;
  const auto plan = planSweep(s, ".");
  for (const auto& j : plan.jobs) {
    EXPECT_EQ(j.seed, 42u);
    EXPECT_FALSE(j.params.contains("replicate"));
  }
  s["replicates"] = 2;
  EXPECT_EQ(errorPath(s), "$.base_scene.seed");
}

TEST(SweepSpec, SemanticErrorsNameThePath) {
  auto s = rockfallSpec();
  s["constraints"][0]["min"] = 200;
  EXPECT_EQ(errorPath(s), "$.constraints[0]");
  s = rockfallSpec();
  s["constraints"].push_back({{"quantity", "froude"}, {"min", 500}});
  EXPECT_EQ(errorPath(s), "$.constraints[1]");
  s = rockfallSpec();
  s["constraints"][0] = {{"quantity", "froude"}, {"min", 1000}};  // consistent, but excludes everything
  EXPECT_EQ(errorPath(s), "$.constraints");
  s = rockfallSpec();
  s["parameters"][1]["path"] = "block";
  EXPECT_EQ(errorPath(s), "$.parameters[1].path");
  s = rockfallSpec();
  s["parameters"][0]["values"] = json::array({1, 1.0});  // schema uniqueItems already treats these as equal
  EXPECT_EQ(errorPath(s).rfind("$.parameters[0].values", 0), 0u);
  s["parameters"][0]["values"] = json::parse("[0.5, 0.50000000000000001]");  // one double after parsing
  EXPECT_EQ(errorPath(s).rfind("$.parameters[0].values", 0), 0u);
  s = rockfallSpec();
  s["derived"]["froude"] = "2 * drop_height_m / nonsense";
  EXPECT_EQ(errorPath(s), "$.derived.froude");
  s = rockfallSpec();
  s["derived"] = {{"a", "b + 1"}, {"b", "a * 2"}};
  s["constraints"][0]["quantity"] = "a";
  EXPECT_EQ(errorPath(s).rfind("$.derived.", 0), 0u);
  s = rockfallSpec();
  s.erase("constraints");
  s["parameters"][0]["values"] = json::array({60.0});  // above the scene schema's 50 m
  EXPECT_EQ(errorPath(s), "$.parameters[0].values[0]");
  s = rockfallSpec();
  s["parameters"] = json::parse(R"([{"path": "drop_height_m", "range": {"start": 1, "stop": 2, "num": 100000}},
                                   {"path": "block.diameter_m", "range": {"start": 1, "stop": 2, "num": 100000}}])");
  EXPECT_EQ(errorPath(s), "$.parameters");  // 10^10 jobs refused before expansion
  // A box without its edges (or a polyhedron without vertices) is refused at planning, not left
  // to fail every job when it runs.
  s = rockfallSpec();
  s["base_scene"]["block"]["shape"] = {{"type", "box"}};
  EXPECT_EQ(errorPath(s), "$.base_scene.block.shape");
  s["base_scene"]["block"]["shape"] = {{"type", "polyhedron"}};
  EXPECT_EQ(errorPath(s), "$.base_scene.block.shape");
  s["base_scene"]["block"]["shape"] = {{"type", "box"}, {"size_m", {1, 1, 1}}};
  EXPECT_EQ(errorPath(s), "(no error)");
}

TEST(SweepSpec, BaseSceneFileRelativeToSpecIsInlined) {
  rocksweep::testing::TempDir dir;
  auto spec = rockfallSpec();
  std::filesystem::create_directories(dir / "scenes");
  {
    std::ofstream out(dir / "scenes" / "rock.json");
    out << spec["base_scene"].dump();
  }
  spec["base_scene"] = "scenes/rock.json";
  {
    std::ofstream out(dir / "spec.json");
    out << spec.dump();
  }
  const auto from_file = planSweepFile(dir / "spec.json");
  const auto inline_plan = planSweep(rockfallSpec(), ".");
  EXPECT_TRUE(from_file.spec["base_scene"].is_object());
  EXPECT_EQ(from_file.spec_hash, inline_plan.spec_hash);  // the stored spec is self-contained
  ASSERT_EQ(from_file.jobs.size(), inline_plan.jobs.size());
  EXPECT_EQ(from_file.jobs[5].job_id, inline_plan.jobs[5].job_id);
}
