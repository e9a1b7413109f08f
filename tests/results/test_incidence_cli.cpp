// Issue 24 through the real `rocksweep`: an unbroken block's d50 is d_i in the store, the charts
// and predict; an old store's metrics are recomputed; predict's printed formula gives its printed
// value; bad incidence input is refused at planning and leaves the store as it was.
#include "support/cli_run.hpp"
#include "support/csv.hpp"
#include "support/files.hpp"
#include "support/synthetic_store.hpp"

#include <rocksweep/sweep/store.hpp>

#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Statement.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

namespace rocksweep::results {
namespace {

using testing::freshTempDir;
using testing::readCsv;

using testing::readFile;
using testing::runCli;

// Incidence that rises with height: 4 of 6 unbroken from 5 m, 1 of 6 from 20 m.
const std::vector<testing::SyntheticPoint> kPoints = {{0.5, 5, 6, 6}, {0.5, 10, 6, 4}, {0.5, 20, 6, 2},
                                                      {1, 5, 6, 4},   {1, 10, 6, 2},   {1, 20, 6, 1}};

TEST(IncidenceCli, AnUnbrokenBlocksD50IsItsSizeInTheStoreTheChartsAndPredict) {
  const auto dir = freshTempDir("inc-d50");
  testing::buildSyntheticStore(dir / "s.db", kPoints);
  {
    SQLite::Database db((dir / "s.db").string(), SQLite::OPEN_READONLY);
    SQLite::Statement v(db,
                        "SELECT block_diameter_m, d50_m, fragmented, survival_ratio FROM v_jobs WHERE state='done' AND "
                        "survival_ratio = 1.0");
    int n = 0;
    while (v.executeStep()) {
      ++n;
      EXPECT_DOUBLE_EQ(v.getColumn(1).getDouble(), v.getColumn(0).getDouble());  // d50 = d_i, not sqrt(d_min d_i)
      EXPECT_EQ(v.getColumn(2).getInt(), 0);
    }
    EXPECT_EQ(n, 6 + 4 + 2 + 4 + 2 + 1);
  }
  const auto charts = runCli({"charts", "--db", (dir / "s.db").string(), "--out", (dir / "out").string(), "--no-render"});
  ASSERT_EQ(charts.exit_code, 0) << charts.output;
  const auto jobs = readCsv(dir / "out" / "jobs.csv");
  for (std::size_t i = 0; i < jobs.rows.size(); ++i)
    if (jobs.num(i, "fragmented") == 0.0) {
      EXPECT_DOUBLE_EQ(jobs.num(i, "d50_m"), jobs.num(i, "block_diameter_m"));
      EXPECT_EQ(jobs.num(i, "relative_breakage"), 0.0);
    }
  const auto fig6 = readCsv(dir / "out" / "fig6_relative_breakage.csv");
  ASSERT_EQ(fig6.rows.size(), 6u);
  EXPECT_DOUBLE_EQ(fig6.num(0, "incidence"), 0.0);  // (0.5 m, 5 m): 0 of 6
  EXPECT_DOUBLE_EQ(fig6.num(0, "d50_mean_m"), 0.5);
  EXPECT_DOUBLE_EQ(fig6.num(5, "incidence"), 5.0 / 6.0);
  const auto pred =
      runCli({"predict", "--db", (dir / "s.db").string(), "--block-diameter-m", "0.5", "--drop-height-m", "5", "--json"});
  ASSERT_EQ(pred.exit_code, 0) << pred.output;
  const auto j = nlohmann::json::parse(pred.output);
  EXPECT_DOUBLE_EQ(j["d50_m"].get<double>(), 0.5);
  EXPECT_EQ(j["incidence"].get<double>(), 0.0);
  EXPECT_TRUE(j["relative_breakage_given_fragmentation"].is_null());
  EXPECT_TRUE(j["psd"].empty());  // the PSD is given fragmentation: none fragmented here
  std::filesystem::remove_all(dir);
}

TEST(IncidenceCli, AnOldStoresMetricsAreFlaggedAndRecomputedToTheNumbersAFreshStoreHas) {
  const auto dir = freshTempDir("inc-old");
  testing::buildSyntheticStore(dir / "s.db", kPoints);
  sweep::Store fresh(dir / "s.db", sweep::Store::Mode::ReadOnly);
  const auto expected = fresh.storedMetrics();
  {
    // What 0.9.0 wrote: metrics version 1 with the interpolated d50 of an unbroken block.
    SQLite::Database db((dir / "s.db").string(), SQLite::OPEN_READWRITE);
    db.exec("UPDATE metrics SET metrics_version = 1, d50_m = 0.158 * block_diameter_m, fragmented = NULL");
  }
  // (The synthetic ids are no scene hashes, so check fails on them anyway; stale metrics are a
  // warning of their own.)
  const auto check = runCli({"check", "--db", (dir / "s.db").string()});
  EXPECT_NE(check.output.find("[warn] metrics rows are of this metrics version"), std::string::npos) << check.output;
  EXPECT_NE(check.output.find("37 done job(s) with missing or older metrics"), std::string::npos) << check.output;
  const auto refresh = runCli({"check", "--db", (dir / "s.db").string(), "--refresh-metrics"});
  EXPECT_NE(refresh.output.find("[ok] metrics rows are of this metrics version"), std::string::npos) << refresh.output;
  sweep::Store after(dir / "s.db", sweep::Store::Mode::ReadOnly);
  EXPECT_EQ(after.storedMetrics(), expected);
  std::filesystem::remove_all(dir);
}

TEST(IncidenceCli, PredictsPrintedFormulaGivesItsPrintedValue) {
  const auto dir = freshTempDir("inc-formula");
  testing::buildSyntheticStore(dir / "s.db", kPoints);
  const double D = 0.7, H = 12.0;
  const auto pred = runCli({"predict", "--db", (dir / "s.db").string(), "--block-diameter-m", "0.7", "--drop-height-m", "12"});
  ASSERT_EQ(pred.exit_code, 0) << pred.output;
  const std::string& t = pred.output;
  auto coefficient = [&](const std::string& name) {
    std::smatch m;
    const std::regex re("[ ,(;]" + name + " = ([-+0-9.eE]+)");
    EXPECT_TRUE(std::regex_search(t, m, re)) << name << " in\n" << t;
    return m.empty() ? NAN : std::stod(m[1].str());
  };
  const double a = coefficient("a"), b = coefficient("b"), b_inf = coefficient("B_inf"), e0 = coefficient("E0"),
               c = coefficient("c"), g = coefficient("g");
  auto printed = [&](const std::string& label) {
    std::smatch m;
    EXPECT_TRUE(std::regex_search(t, m, std::regex("\\n  " + label + " = ([-+0-9.eE]+),"))) << label << " in\n" << t;
    return m.empty() ? NAN : std::stod(m[1].str());
  };
  const double e = g * H;
  const double p = 1.0 - std::exp(-a * std::pow(D, b) * e);
  const double brk = b_inf * (1.0 - std::exp(-(e * std::pow(D, c) / e0)));
  EXPECT_NEAR(printed("P"), p, 1e-5 * std::max(1.0, p));
  EXPECT_NEAR(printed("B_r\\|frag"), brk, 1e-5);
  EXPECT_NEAR(printed("E\\[B_r\\]"), p * brk, 1e-5);
  std::filesystem::remove_all(dir);
}

TEST(IncidenceCli, BadIncidenceInputIsRefusedAtPlanningAndTheStoreIsUnchanged) {
  const auto dir = freshTempDir("inc-bad");
  testing::buildSyntheticStore(dir / "s.db", kPoints);
  const std::string before = readFile(dir / "s.db");
  const nlohmann::json base = nlohmann::json::parse(readFile(ROCKSWEEP_SOURCE_DIR "/schemas/examples/default.json"));
  struct Case {
    const char* pointer;
    nlohmann::json value;
    const char* path;
  };
  const Case cases[] = {{"/replicates/incidence/fragmented_share", 1.5, "$.replicates.incidence.fragmented_share"},
                        {"/replicates/incidence/fragmented_share", 0.0, "$.replicates.incidence.fragmented_share"},
                        {"/replicates/incidence/half_width", 0.0, "$.replicates.incidence.half_width"},
                        {"/replicates/target/standard_error", -0.1, "$.replicates.target.standard_error"},
                        {"/replicates/min", 5, "$.replicates.min"},
                        {"/replicates/min", 40, "$.replicates.max"}};
  int k = 0;
  for (const auto& c : cases) {
    nlohmann::json spec = base;
    spec[nlohmann::json::json_pointer(c.pointer)] = c.value;
    const auto file = dir / ("spec" + std::to_string(k++) + ".json");
    std::ofstream(file) << spec.dump();
    for (const char* cmd : {"plan", "run"}) {
      const auto r = runCli({cmd, file.string(), "--db", (dir / "s.db").string()});
      EXPECT_EQ(r.exit_code, 2) << cmd << " " << c.pointer << "\n" << r.output;
      EXPECT_NE(r.output.find(c.path), std::string::npos) << cmd << " " << c.pointer << "\n" << r.output;
    }
  }
  EXPECT_EQ(readFile(dir / "s.db"), before);
  // The charts' own option: refused before the output folder exists.
  const auto charts =
      runCli({"charts", "--db", (dir / "s.db").string(), "--out", (dir / "o").string(), "--fragmented-share", "1"});
  EXPECT_EQ(charts.exit_code, 2) << charts.output;
  EXPECT_NE(charts.output.find("--fragmented-share"), std::string::npos) << charts.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "o"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rocksweep::results
