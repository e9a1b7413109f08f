// Integration: the real `rocksweep` executable, on a synthetic store and on a real smoke sweep.
#include "support/csv.hpp"
#include "support/synthetic_store.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>
#include <vector>

namespace rocksweep::results {
namespace {

using testing::freshTempDir;
using testing::readCsv;

struct Run {
  int exit_code;
  std::string output;
};

// Runs the rocksweep binary with `args` (already shell-quoted), stdout+stderr captured.
Run rocksweep(const std::string& args, const std::filesystem::path& log) {
  const std::string cmd = std::string("'") + ROCKSWEEP_BINARY + "' " + args + " > '" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

TEST(ResultsCli, ChartsAndPredictOnAStore) {
  const auto dir = freshTempDir("cli-synthetic");
  testing::buildSyntheticStore(dir / "s.db", {{0.5, 5, 2}, {0.5, 20, 2}, {1, 5, 2}, {1, 20, 2}, {1, 50, 2}});
  const auto charts = rocksweep("charts --db " + q(dir / "s.db") + " --out " + q(dir / "out") + " --no-render", dir / "log1");
  ASSERT_EQ(charts.exit_code, 0) << charts.output;
  EXPECT_NE(charts.output.find("10 jobs, 5 (d_i, H_i) points"), std::string::npos) << charts.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "fig6_relative_breakage.csv"));

  const auto pred =
      rocksweep("predict --db " + q(dir / "s.db") + " --block-diameter-m 0.7 --drop-height-m 10 --json", dir / "log2");
  ASSERT_EQ(pred.exit_code, 0) << pred.output;
  const auto j = nlohmann::json::parse(pred.output);
  EXPECT_GT(j["relative_breakage"].get<double>(), 0.0);
  EXPECT_GT(j["d50_m"].get<double>(), 0.0);
  EXPECT_EQ(j["support"].size(), 4u);
  // The design equation beside the interpolation: each part a value and its band, or why not.
  for (const char* part : {"incidence", "breakage_given_fragmentation", "expected"}) {
    ASSERT_TRUE(j["design_equation"].contains(part)) << pred.output;
    EXPECT_TRUE(j["design_equation"][part].contains("band_95") || j["design_equation"][part].contains("error"))
        << j["design_equation"][part].dump();
  }
  // Incidence apart from intensity, every interval inside [0, 1].
  for (const char* k : {"incidence_interval_95", "relative_breakage_interval_95"}) {
    ASSERT_TRUE(j[k].is_array()) << k;
    EXPECT_GE(j[k][0].get<double>(), 0.0) << k;
    EXPECT_LE(j[k][1].get<double>(), 1.0) << k;
  }
  // The whole PSD and the fitted block-size distributions, with the replicates' intervals.
  ASSERT_EQ(j["psd"].size(), 41u) << pred.output;
  EXPECT_NEAR(j["psd"].back()["size_m"].get<double>(), 0.7, 1e-12);
  EXPECT_NEAR(j["psd"].back()["passing_fraction"].get<double>(), 1.0, 1e-12);
  EXPECT_TRUE(j["psd"][20]["passing_fraction_interval_95"].is_array());
  EXPECT_GT(j["power_law"]["exponent"]["value"].get<double>(), 0.0);
  EXPECT_GT(j["rosin_rammler"]["size_m"]["value"].get<double>(), 0.0);

  const auto frag = rocksweep("export --db " + q(dir / "s.db") + " --fragments " + q(dir / "frag") + " --json", dir / "log5");
  ASSERT_EQ(frag.exit_code, 0) << frag.output;
  const auto fj = nlohmann::json::parse(frag.output);
  EXPECT_EQ(fj["fragments"]["points"], 5);
  EXPECT_TRUE(std::filesystem::exists(dir / "frag" / "points.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "frag" / "d1m_H20m" / "number_volume.csv"));
  const auto neither = rocksweep("export --db " + q(dir / "s.db"), dir / "log6");
  EXPECT_EQ(neither.exit_code, 2) << neither.output;
  EXPECT_NE(neither.output.find("--fragments"), std::string::npos) << neither.output;
  const auto meta = nlohmann::json::parse(std::ifstream(dir / "out" / "charts.json"));
  EXPECT_NE(meta["design_fit"]["form"].get<std::string>().find("P = 1 - exp(-a (d_i/1 m)^b g H_i)"), std::string::npos);
  EXPECT_TRUE(meta["design_fit"]["incidence"].contains("a") || meta["design_fit"]["incidence"].contains("error"));

  const auto outside = rocksweep("predict --db " + q(dir / "s.db") + " --block-diameter-m 0.7 --drop-height-m 40", dir / "log3");
  EXPECT_EQ(outside.exit_code, 2) << outside.output;
  EXPECT_NE(outside.output.find("outside the swept heights"), std::string::npos) << outside.output;

  const auto missing = rocksweep("charts --db " + q(dir / "nope.db") + " --out " + q(dir / "o2"), dir / "log4");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("no store at"), std::string::npos) << missing.output;
  std::filesystem::remove_all(dir);
}

std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A tiny real sweep (the smoke example's scene, 1 replicate): its own name, set name and S.
std::filesystem::path tinySpec(const std::filesystem::path& dir, const std::string& name, const char* parameter_set,
                               double selection_S_kg_J, const std::vector<double>& sizes, const std::vector<double>& heights) {
  auto spec = nlohmann::json::parse(std::ifstream(std::filesystem::path(ROCKSWEEP_SOURCE_DIR) / "schemas/examples/smoke.json"));
  spec["name"] = name;
  if (parameter_set)
    spec["parameter_set"] = parameter_set;
  else
    spec.erase("parameter_set");
  spec["base_scene"]["breakage"]["selection_S_kg_J"] = selection_S_kg_J;
  spec["parameters"][0]["values"] = sizes;
  spec["parameters"][1]["values"] = heights;
  spec["replicates"] = 1;
  const auto path = dir / (name + ".json");
  std::ofstream(path) << spec.dump(2);
  return path;
}

// Two real stores, run once for the tests below: A (the lab S, named), B (S / 50, named, one
// block size that A lacks).
class TwoStores : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = freshTempDir("cli-two-stores");
    for (const auto& [name, set, S, sizes] :
         {std::tuple<std::string, const char*, double, std::vector<double>>{"lab", "Lab set for the test", 0.002, {0.5}},
          {"field", "Field S for the test", 4e-05, {0.5, 0.75}}}) {
      const auto spec = tinySpec(dir_, name, set, S, sizes, name == "lab" ? std::vector<double>{5, 10} : std::vector<double>{5});
      const auto run = rocksweep("run " + q(spec) + " --db " + q(dir_ / (name + ".db")), dir_ / (name + ".log"));
      ASSERT_EQ(run.exit_code, 0) << run.output;
    }
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }
  static inline std::filesystem::path dir_;
};

// Every chart and charts.json name the parameter set and the engine model version.
TEST_F(TwoStores, ChartsNameTheParameterSetAndModelVersion) {
  const auto out = dir_ / "named";
  const auto charts = rocksweep("charts --db " + q(dir_ / "lab.db") + " --out " + q(out) + " --formats svg", dir_ / "n.log");
  ASSERT_EQ(charts.exit_code, 0) << charts.output;
  const auto jobs = readCsv(out / "jobs.csv");
  ASSERT_EQ(jobs.rows.size(), 2u);
  const std::string version = jobs.str(0, "model_version");
  ASSERT_FALSE(version.empty());
  const auto meta = nlohmann::json::parse(std::ifstream(out / "charts.json"));
  const auto& ps = meta["parameter_set"];
  EXPECT_EQ(ps["names"], nlohmann::json::array({"Lab set for the test"})) << ps.dump();
  EXPECT_EQ(ps["label"], "Lab set for the test");
  EXPECT_EQ(ps["model_versions"], nlohmann::json::array({version}));
  EXPECT_EQ(ps["values"]["selection_S_kg_J"], 0.002);
  EXPECT_EQ(ps["values"]["t10_max_pct"], 47.5);
  EXPECT_EQ(ps["values"]["d_min_fraction"], 0.1);
  EXPECT_EQ(ps["values"]["block_shape"], "sphere");
  EXPECT_EQ(ps["values"]["fragment_shape"], "sphere");
  const std::string text = ps["text"].get<std::string>();
  // The rock first (issue 24: a granite sweep's charts must not read like limestone's), then the set.
  EXPECT_EQ(text.rfind("Lab set for the test (rock: ", 0), 0u) << text;
  EXPECT_NE(text.find(" kg/m3), S = 0.002 kg/J, t10_max = 47.5 %"), std::string::npos) << text;
  EXPECT_NE(text.find("sphere block, sphere fragments"), std::string::npos) << text;
  EXPECT_NE(text.find("; engine model " + version), std::string::npos) << text;
  EXPECT_NE(charts.output.find("parameter set: " + text), std::string::npos) << charts.output;
  // The scripts carry it as literal enhanced text; the SVG shows the words.
  for (const char* stem : {"fig5_psd", "fig6a_br_froude", "fig6b_br_length", "fig7_incidence"}) {
    const std::string gp = readText(out / (std::string(stem) + ".gp"));
    EXPECT_NE(gp.find("Parameter set: Lab set for the test; engine model " + version), std::string::npos) << stem;
    EXPECT_NE(gp.find("kg/m3), S = 0.002 kg/J, t10\\\\_max = 47.5 %"), std::string::npos) << stem << ":\n" << gp.substr(0, 2000);
    EXPECT_NE(gp.find("engine model " + version), std::string::npos) << stem;
    const std::string svg = readText(out / (std::string(stem) + ".svg"));
    EXPECT_NE(svg.find("Parameter set: Lab set for the test; engine model " + version), std::string::npos) << stem;
    EXPECT_NE(svg.find("kg/m3), S = 0.002 kg/J, t10_max = 47.5 %"), std::string::npos) << stem;
  }
}

// A store whose spec names no set (here one written before the key existed) says so.
TEST(ResultsCli, UnnamedSetSaysSo) {
  const auto dir = freshTempDir("cli-unnamed");
  testing::buildSyntheticStore(dir / "s.db", {{0.5, 5, 2}, {1, 20, 2}});
  const auto charts = rocksweep("charts --db " + q(dir / "s.db") + " --out " + q(dir / "out") + " --no-render", dir / "log");
  ASSERT_EQ(charts.exit_code, 0) << charts.output;
  const auto meta = nlohmann::json::parse(std::ifstream(dir / "out" / "charts.json"));
  EXPECT_EQ(meta["parameter_set"]["label"], "unnamed set");
  EXPECT_EQ(meta["parameter_set"]["names"], nlohmann::json::array({nullptr}));
  EXPECT_EQ(meta["parameter_set"]["text"].get<std::string>().rfind("unnamed set (rock: ", 0), 0u) << meta["parameter_set"].dump();
  EXPECT_NE(meta["parameter_set"]["text"].get<std::string>().find(", S = 0.002 kg/J"), std::string::npos)
      << meta["parameter_set"].dump();
  EXPECT_NE(readText(dir / "out" / "fig6a_br_froude.gp").find("Parameter set: unnamed set; engine model synthetic"),
            std::string::npos);
  EXPECT_NE(readText(dir / "out" / "fig6a_br_froude.gp").find("{/*0.8 (rock: "), std::string::npos);
  EXPECT_NE(readText(dir / "out" / "fig5_psd.gp").find("engine model synthetic"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// --compare: the second store's points on Figs. 6a/6b (dashed, open), its CSV and charts.json section.
TEST_F(TwoStores, CompareOverlaysASecondStore) {
  const auto out = dir_ / "compared";
  const auto alone =
      rocksweep("charts --db " + q(dir_ / "field.db") + " --out " + q(dir_ / "field-alone") + " --no-render", dir_ / "c0.log");
  ASSERT_EQ(alone.exit_code, 0) << alone.output;
  const auto charts = rocksweep(
      "charts --db " + q(dir_ / "lab.db") + " --compare " + q(dir_ / "field.db") + " --out " + q(out) + " --formats svg",
      dir_ / "c.log");
  ASSERT_EQ(charts.exit_code, 0) << charts.output;
  // The compared points are the second store's own (as its charts give them), size by size.
  const auto own = readCsv(dir_ / "field-alone" / "fig6_relative_breakage.csv");
  const auto cmp = readCsv(out / "compare_relative_breakage.csv");
  ASSERT_EQ(cmp.rows.size(), 2u);
  ASSERT_EQ(own.rows.size(), 2u);
  const auto meta = nlohmann::json::parse(std::ifstream(out / "charts.json"));
  const auto& c = meta["compare"];
  ASSERT_EQ(c["points"].size(), 2u) << c.dump();
  for (std::size_t r = 0; r < 2; ++r) {
    EXPECT_EQ(cmp.num(r, "block_diameter_m"), own.num(r, "block_diameter_m"));
    EXPECT_EQ(cmp.num(r, "br_mean"), own.num(r, "br_mean"));
    EXPECT_EQ(cmp.num(r, "d50_mean_m"), own.num(r, "d50_mean_m"));
    EXPECT_EQ(c["points"][r]["br_mean"].get<double>(), own.num(r, "br_mean"));
  }
  // Colours follow the block size: 0.5 m is the first store's series 1, 0.75 m (only in B) is 2.
  EXPECT_EQ(cmp.num(0, "series"), 1.0);
  EXPECT_EQ(cmp.num(1, "series"), 2.0);
  EXPECT_EQ(c["parameter_set"]["names"], nlohmann::json::array({"Field S for the test"}));
  EXPECT_EQ(c["parameter_set"]["values"]["selection_S_kg_J"], 4e-05);
  EXPECT_EQ(c["n_jobs"], 2);
  EXPECT_EQ(c["csv"], "compare_relative_breakage.csv");
  EXPECT_TRUE(meta["csv_units"].contains("compare_relative_breakage.csv"));
  EXPECT_EQ(meta["parameter_set"]["names"], nlohmann::json::array({"Lab set for the test"}));
  for (const char* stem : {"fig6a_br_froude", "fig6b_br_length"}) {
    const std::string gp = readText(out / (std::string(stem) + ".gp"));
    EXPECT_NE(gp.find("\"compare_relative_breakage.csv\" skip 1 using ($1==1 ?"), std::string::npos) << stem;
    EXPECT_NE(gp.find("\"compare_relative_breakage.csv\" skip 1 using ($1==2 ?"), std::string::npos) << stem;
    EXPECT_NE(gp.find("dt 2 pt 6"), std::string::npos) << stem;
    EXPECT_NE(gp.find("title \"d_i = 0.75 m\""), std::string::npos) << stem;
    const std::string svg = readText(out / (std::string(stem) + ".svg"));
    EXPECT_NE(svg.find("solid, filled: Lab set for the test; engine model "), std::string::npos) << stem;
    EXPECT_NE(svg.find("dashed, open: Field S for the test; engine model "), std::string::npos) << stem;
    EXPECT_NE(svg.find("kg/m3), S = 4e-05 kg/J, t10_max = 47.5 %"), std::string::npos) << stem;
    // Key entries naming each store's set and model version.
    EXPECT_NE(svg.find("Lab set for the test, engine model "), std::string::npos) << stem;
    EXPECT_NE(svg.find("Field S for the test, engine model "), std::string::npos) << stem;
  }
  // Fig. 5 stays the first store's alone.
  EXPECT_EQ(readText(out / "fig5_psd.gp").find("compare"), std::string::npos);
}

// Bad --compare input: exit 2 naming --compare and the file, and no output folder.
TEST_F(TwoStores, BadCompareWritesNothing) {
  const auto empty = dir_ / "empty.db";
  testing::createStore(empty);  // a real store with no job
  std::ofstream(dir_ / "not-a-store.db") << "hello";
  int n = 0;
  for (const auto& b : {dir_ / "missing.db", empty, dir_ / "not-a-store.db"}) {
    const auto out = dir_ / ("bad-out-" + std::to_string(n++));
    const auto r = rocksweep("charts --db " + q(dir_ / "lab.db") + " --compare " + q(b) + " --out " + q(out), dir_ / "b.log");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("--compare"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(b.filename().string()), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << b;
  }
}

// The HDF5 export as a user opens it: h5dump (Debian's hdf5-tools, installed by
// scripts/install-deps.sh) lists /metrics, and every dataset has a `units` attribute.
TEST(ResultsCli, Hdf5ExportHasMetricsWithUnits) {
  const auto dir = freshTempDir("cli-hdf5");
  const int done = testing::buildSyntheticStore(dir / "s.db", {{0.5, 5, 2}, {1, 20, 2}});
  const auto exp = rocksweep("export --db " + q(dir / "s.db") + " --hdf5 " + q(dir / "s.h5"), dir / "log1");
  ASSERT_EQ(exp.exit_code, 0) << exp.output;
  if (std::system("command -v h5dump > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "h5dump (Debian package hdf5-tools) is not installed; scripts/install-deps.sh installs it";
  const std::string cmd = "h5dump -A " + q(dir / "s.h5") + " > " + q(dir / "dump.txt") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(dir / "dump.txt");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  // Each DATASET block, up to the next one, holds its units attribute.
  std::size_t datasets = 0;
  std::map<std::string, std::string> units;
  std::string group;
  for (std::size_t at = text.find("DATASET \""); at != std::string::npos; at = text.find("DATASET \"", at + 1)) {
    ++datasets;
    const auto name_end = text.find('"', at + 9);
    const std::string name = text.substr(at + 9, name_end - at - 9);
    const auto group_at = text.rfind("GROUP \"", at);
    const std::string grp = text.substr(group_at + 7, text.find('"', group_at + 7) - group_at - 7);
    const auto next = text.find("DATASET \"", at + 1);
    const std::string block = text.substr(at, next == std::string::npos ? std::string::npos : next - at);
    const auto attr = block.find("ATTRIBUTE \"units\"");
    ASSERT_NE(attr, std::string::npos) << grp << "/" << name << " has no units attribute:\n" << block;
    const auto value = block.find("(0): \"", attr);
    ASSERT_NE(value, std::string::npos) << block;
    units[grp + "/" + name] = block.substr(value + 6, block.find('"', value + 6) - value - 6);
  }
  EXPECT_GT(datasets, 20u);
  EXPECT_EQ(units.at("metrics/d50_m"), "m");
  EXPECT_EQ(units.at("metrics/relative_breakage"), "1");
  EXPECT_EQ(units.at("metrics/H_over_d50"), "1");
  EXPECT_EQ(units.at("metrics/fines_fraction"), "1");
  EXPECT_EQ(units.at("fragments/volume_m3"), "m3");
  EXPECT_EQ(units.at("fragments/mass_kg"), "kg");
  EXPECT_EQ(units.at("jobs/job_id"), "none");
  EXPECT_EQ(units.at("parameters/drop_height_m"), "m");
  EXPECT_EQ(units.at("summary/fines_mass_kg"), "kg");
  EXPECT_EQ(units.at("summary/n_fragments"), "1");
  for (const char* m : {"froude", "relative_breakage_fractal", "resolved_mass_fraction", "n_fragments",
                        "largest_fragment_fraction", "block_diameter_m", "drop_height_m"})
    EXPECT_TRUE(units.count(std::string("metrics/") + m)) << m;
  // One row per done job: the charted ones and the done job whose result failed (NaN metrics).
  const std::string col = "h5dump -d /metrics/d50_m " + q(dir / "s.h5") + " > " + q(dir / "d50.txt");
  ASSERT_EQ(std::system(col.c_str()), 0);
  std::ifstream d50(dir / "d50.txt");
  std::stringstream d50s;
  d50s << d50.rdbuf();
  EXPECT_NE(d50s.str().find("( " + std::to_string(done + 1) + " )"), std::string::npos) << d50s.str();
  std::filesystem::remove_all(dir);
}

// The real chain: sweep the smoke example with the engine, then charts and predict from its store.
TEST(ResultsCli, RelativeBreakageGrowsWithHeightOnTheSmokeSweep) {
  const std::filesystem::path spec = std::filesystem::path(ROCKSWEEP_SOURCE_DIR) / "schemas/examples/smoke.json";
  ASSERT_TRUE(std::filesystem::exists(spec)) << spec << " is missing: the README's example must be in the tree";
  const auto dir = freshTempDir("cli-smoke");
  const auto run = rocksweep("run " + q(spec) + " --db " + q(dir / "smoke.db"), dir / "run.log");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto charts =
      rocksweep("charts --db " + q(dir / "smoke.db") + " --out " + q(dir / "charts") + " --formats png", dir / "charts.log");
  ASSERT_EQ(charts.exit_code, 0) << charts.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "charts" / "fig6a_br_froude.png"));

  const auto fig6 = readCsv(dir / "charts" / "fig6_relative_breakage.csv");
  std::map<double, std::vector<std::pair<double, double>>> by_size;  // d -> (H, B_r mean)
  for (std::size_t r = 0; r < fig6.rows.size(); ++r) {
    by_size[fig6.num(r, "block_diameter_m")].emplace_back(fig6.num(r, "drop_height_m"), fig6.num(r, "br_mean"));
  }
  int checked = 0;
  for (auto& [d, pts] : by_size) {
    if (pts.size() < 2) continue;
    std::sort(pts.begin(), pts.end());
    EXPECT_GT(pts.back().second, pts.front().second)
        << "d_i = " << d << " m: B_r at H = " << pts.back().first << " m is not above H = " << pts.front().first << " m";
    ++checked;
    // predict at a swept point returns that point's replicate mean.
    std::ostringstream args;
    args.precision(17);
    args << "predict --db " << q(dir / "smoke.db") << " --block-diameter-m " << d << " --drop-height-m " << pts.back().first
         << " --json";
    const auto pred = rocksweep(args.str(), dir / "predict.log");
    ASSERT_EQ(pred.exit_code, 0) << pred.output;
    EXPECT_NEAR(nlohmann::json::parse(pred.output)["relative_breakage"].get<double>(), pts.back().second, 1e-9);
  }
  EXPECT_GT(checked, 0) << "the smoke sweep has no block size with two heights";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rocksweep::results
