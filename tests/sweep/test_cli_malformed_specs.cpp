// At least 20 malformed specs: each gives exit code 2, names the JSON path of the problem, and
// leaves an existing store byte-for-byte unchanged (and creates no store where none was).
#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/specs.hpp"
#include "support/store_rows.hpp"
#include "support/temp_dir.hpp"
#include "support/sweep_plans.hpp"

#include <gtest/gtest.h>

#include <functional>

using nlohmann::json;
using namespace rocksweep::testing;
using namespace rocksweep::testing;

namespace {

struct BadSpec {
  std::string name;
  std::function<std::string()> text;  // the spec file's content
  std::string path;                   // JSON path the message must name
};

json valid() { return json::parse(twoSphereSpec("malformed", {.end_time_s = 0.001})); }
std::function<std::string()> edit(std::function<void(json&)> f) {
  return [f] {
    json s = valid();
    f(s);
    return s.dump(1);
  };
}
std::function<std::string()> raw(std::string text) {
  return [text] { return text; };
}

std::vector<BadSpec> badSpecs() {
  return {
      {"syntax_error", raw(R"({"name": "x", "parameters": [)"), "$"},
      {"not_an_object", raw("[1, 2, 3]"), "$"},
      {"unknown_top_level_key", edit([](json& s) { s["paramters"] = s["parameters"]; }), "$"},
      {"missing_required_name", edit([](json& s) { s.erase("name"); }), "$"},
      {"name_bad_characters", edit([](json& s) { s["name"] = "../etc/x"; }), "$.name"},
      {"replicates_wrong_type", edit([](json& s) { s["replicates"] = "3"; }), "$.replicates"},
      {"replicates_out_of_range", edit([](json& s) { s["replicates"] = 0; }), "$.replicates"},
      {"empty_grid", edit([](json& s) { s["parameters"][0]["values"] = json::array(); }), "$.parameters[0].values"},
      {"unknown_axis_key", edit([](json& s) { s["parameters"][0]["valeus"] = json::array({1}); }), "$.parameters[0]"},
      {"range_num_zero", edit([](json& s) {
         s["parameters"][1] = {{"path", "particles[1].radius_m"}, {"range", {{"start", 0.01}, {"stop", 0.02}, {"num", 0}}}};
       }),
       "$.parameters[1]"},
      {"log_range_nonpositive", edit([](json& s) {
         s["parameters"][1] = {{"path", "particles[1].radius_m"},
                               {"range", {{"start", -1}, {"stop", 0.02}, {"num", 3}, {"scale", "log"}}}};
       }),
       "$.parameters[1].range.start"},
      {"zip_unequal_lengths", edit([](json& s) {
         s["parameters"] = json::array({{{"zip", json::array({s["parameters"][0], s["parameters"][1]})}}});
       }),
       "$.parameters[0].zip[1]"},
      {"duplicate_values", edit([](json& s) { s["parameters"][1]["values"] = json::parse("[0.01, 0.010]"); }),
       "$.parameters[1].values"},
      {"bad_path_syntax", edit([](json& s) { s["parameters"][1]["path"] = "particles[1]..radius_m"; }), "$.parameters[1].path"},
      {"overlapping_paths", edit([](json& s) {
         s["parameters"].push_back({{"path", "particles[1]"}, {"values", json::array({1})}});
       }),
       "$.parameters[2].path"},
      {"index_not_in_base_scene", edit([](json& s) { s["parameters"][1]["path"] = "particles[7].radius_m"; }),
       "$.parameters[1].path"},
      {"sweeping_the_seed", edit([](json& s) {
         s["parameters"].push_back({{"path", "seed"}, {"values", json::array({1, 2})}});
       }),
       "$.parameters[2].path"},
      {"value_outside_scene_range", edit([](json& s) {
         s["parameters"][1]["values"] = json::array({0.01, -0.5});
       }),
       "$.parameters[1]"},
      {"base_scene_out_of_range", edit([](json& s) { s["base_scene"]["materials"]["rock"]["poisson_ratio"] = 0.7; }),
       "$.base_scene.materials.rock.poisson_ratio"},
      {"base_scene_unknown_key", edit([](json& s) { s["base_scene"]["gravity"] = 9.81; }), "$.base_scene"},
      {"base_scene_file_missing", edit([](json& s) { s["base_scene"] = "no-such-scene.json"; }), "$.base_scene"},
      {"base_scene_file_syntax_error", edit([](json& s) { s["base_scene"] = "broken-scene.json"; }), "$.base_scene"},
      {"constraint_min_above_max",
       edit([](json& s) { s["constraints"] = json::parse(R"([{"quantity": "seed", "min": 10, "max": 1}])"); }),
       "$.constraints[0]"},
      {"contradictory_constraints", edit([](json& s) {
         s["constraints"] = json::parse(R"([{"quantity": "speed", "max": 1}, {"quantity": "speed", "min": 2}])");
         s["derived"] = {{"speed", "particles[0].velocity_m_s[0]"}};
       }),
       "$.constraints[1]"},
      {"constraints_exclude_everything", edit([](json& s) {
         s["constraints"] = json::parse(R"([{"quantity": "speed", "min": 100}])");
         s["derived"] = {{"speed", "particles[0].velocity_m_s[0]"}};
       }),
       "$.constraints"},
      {"derived_syntax_error", edit([](json& s) {
         s["derived"] = {{"speed", "2 * (particles[0].velocity_m_s[0]"}};
       }),
       "$.derived.speed"},
      {"derived_unknown_quantity", edit([](json& s) {
         s["derived"] = {{"speed", "2 * velocity"}};
       }),
       "$.derived.speed"},
      {"constraint_unknown_quantity",
       edit([](json& s) { s["constraints"] = json::parse(R"([{"quantity": "nope", "min": 1}])"); }), "$.constraints[0].quantity"},
      {"grid_too_large", edit([](json& s) {
         s["parameters"] =
             json::parse(R"([{"path": "particles[0].radius_m", "range": {"start": 0.001, "stop": 0.01, "num": 100000}},
                                          {"path": "particles[1].radius_m", "range": {"start": 0.001, "stop": 0.01, "num": 100000}}])");
       }),
       "$.parameters"},
      {"replicates_and_seeds", edit([](json& s) {
         s["seeds"] = json::array({1, 2});
       }),
       "$.seeds"},
      {"deeply_nested", raw(std::string(100000, '[') + std::string(100000, ']')), "$"},
      {"huge_number", raw(R"({"name": "x", "base_scene": {}, "parameters": [], "replicates": 1e999})"), "$"},
  };
}

class MalformedSpecs : public ::testing::Test {
 protected:
  void SetUp() override {
    writeFile(dir_ / "broken-scene.json", R"({"materials": {)");
    writeFile(dir_ / "good.json", valid().dump());
    const auto r = runCli({"run", (dir_ / "good.json").string(), "--db", store().string(), "--workers", "2", "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ASSERT_FALSE(std::filesystem::exists(store().string() + "-wal"));  // cleanly closed: the file is the whole store
  }
  std::filesystem::path store() const { return dir_ / "store.db"; }
  TempDir dir_;
};

}  // namespace

TEST_F(MalformedSpecs, EachExitsTwoNamesThePathAndLeavesTheStoreUntouched) {
  const auto specs = badSpecs();
  ASSERT_GE(specs.size(), 20u);
  const std::string before = readFile(store());
  const std::string lock_before = readFile(store().string() + "-lock");
  for (const auto& bad : specs) {
    SCOPED_TRACE(bad.name);
    const auto spec = dir_ / (bad.name + ".json");
    writeFile(spec, bad.text());
    for (const char* command : {"run", "plan"}) {
      const auto r = runCli({command, spec.string(), "--db", store().string()});
      EXPECT_EQ(r.exit_code, 2) << command << ": " << r.output;
      // The message starts with the path: "rocksweep: error: $.parameters[1].path: ...".
      EXPECT_NE(r.output.find("rocksweep: error: " + bad.path), std::string::npos) << command << ": " << r.output;
    }
    EXPECT_EQ(readFile(store()), before);
    EXPECT_EQ(readFile(store().string() + "-lock"), lock_before);
    EXPECT_FALSE(std::filesystem::exists(store().string() + "-wal"));
    // Nothing is created for a store that does not exist yet.
    const auto fresh = dir_ / "fresh" / "new.db";
    EXPECT_EQ(runCli({"run", spec.string(), "--db", fresh.string()}).exit_code, 2);
    EXPECT_FALSE(std::filesystem::exists(fresh.parent_path()));
  }
}
