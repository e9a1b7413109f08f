// Integration: the real `rocksweep` executable, on a synthetic store and on a real smoke sweep.
#include "csv_read.hpp"
#include "synthetic_store.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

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
  // The design equation beside the interpolation: a value and its band, or why not.
  for (const char* fit : {"fit_froude", "fit_h_over_d50"}) {
    ASSERT_TRUE(j.contains(fit)) << pred.output;
    EXPECT_TRUE(j[fit].contains("band_95") || j[fit].contains("error")) << j[fit].dump();
  }
  EXPECT_TRUE(j.contains("relative_breakage_interval_95"));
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
  EXPECT_EQ(meta["design_fit"]["form"], "B_r = 1 - exp(-(x / x0)^k)");
  EXPECT_TRUE(meta["design_fit"]["froude"].contains("x0") || meta["design_fit"]["froude"].contains("error"));

  const auto outside = rocksweep("predict --db " + q(dir / "s.db") + " --block-diameter-m 0.7 --drop-height-m 40", dir / "log3");
  EXPECT_EQ(outside.exit_code, 2) << outside.output;
  EXPECT_NE(outside.output.find("outside the swept heights"), std::string::npos) << outside.output;

  const auto missing = rocksweep("charts --db " + q(dir / "nope.db") + " --out " + q(dir / "o2"), dir / "log4");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("no store at"), std::string::npos) << missing.output;
  std::filesystem::remove_all(dir);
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
