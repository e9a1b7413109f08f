// Charts and CSVs from a small store built here with the contract schema.
#include <rocksweep/common/input_error.hpp>
#include <rocksweep/results/charts.hpp>

#include "support/csv.hpp"
#include "support/synthetic_store.hpp"

#include <SQLiteCpp/SQLiteCpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>

namespace rocksweep::results {
namespace {

using testing::buildSyntheticStore;
using testing::contentsOf;
using testing::freshTempDir;
using testing::readCsv;

// Table 4 shape, small: 3 sizes x 3 heights with 2.5 <= Fr <= 100, 3 replicates.
std::vector<testing::SyntheticPoint> smallSweep() {
  std::vector<testing::SyntheticPoint> pts;
  for (const double d : {0.5, 1.0, 2.0}) {
    for (const double h : {5.0, 20.0, 50.0}) {
      const double fr = 2.0 * h / d;
      if (fr >= 2.5 && fr <= 100.0) pts.push_back({d, h, 3});
    }
  }
  return pts;
}

// Independent B_r of a stored result: exact integral of the fragment step CDF over
// [0.05 d_i, d_i] (fines lumped at the scene's d_min = 0.05 d_i), divided by the band's B_p.
double independentBr(const nlohmann::json& result, double d_i) {
  std::vector<std::pair<double, double>> pieces;
  double total = result["fines_mass_kg"].get<double>();
  for (const auto& f : result["fragments"]) {
    pieces.emplace_back(std::min(d_i, f["diameter_m"].get<double>()), f["mass_kg"].get<double>());
    total += f["mass_kg"].get<double>();
  }
  std::sort(pieces.begin(), pieces.end());
  const double lo = 0.05 * d_i;
  double b = 0.0, cum = result["fines_mass_kg"].get<double>(), at = lo;
  for (const auto& [d, m] : pieces) {
    if (d > at) {
      b += (cum / total) * std::log(d / at);
      at = d;
    }
    cum += m;
  }
  b += (cum / total) * std::log(d_i / at);
  return b / (std::log(1.0 / 0.15) + 0.5 * std::log(3.0));
}

class ChartsFromStore : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = freshTempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    db_ = dir_ / "store.db";
    n_done_ = buildSyntheticStore(db_, smallSweep());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::map<std::string, nlohmann::json> storedResults() const {
    SQLite::Database db(db_.string());
    SQLite::Statement q(db, "SELECT job_id, result_json FROM results JOIN jobs USING(job_id) WHERE state='done'");
    std::map<std::string, nlohmann::json> out;
    while (q.executeStep()) out[q.getColumn(0).getString()] = nlohmann::json::parse(q.getColumn(1).getString());
    return out;
  }
  std::pair<std::uint64_t, std::int64_t> storedSeedAndReplicate(const std::string& job_id) const {
    SQLite::Database db(db_.string());
    SQLite::Statement q(db,
                        "SELECT j.seed, json_extract(s.params_json, '$.replicate') FROM jobs j JOIN sweep_jobs s USING(job_id) "
                        "WHERE job_id=?");
    q.bind(1, job_id);
    if (!q.executeStep()) throw std::runtime_error("no job " + job_id);
    return {static_cast<std::uint64_t>(q.getColumn(0).getInt64()), q.getColumn(1).getInt64()};
  }
  std::filesystem::path dir_, db_;
  int n_done_ = 0;
};

TEST_F(ChartsFromStore, CsvValuesEqualTheStore) {
  ChartOptions o;
  o.render = false;
  const auto report = writeCharts(contentsOf(db_), dir_ / "charts", o);
  EXPECT_EQ(report.n_jobs, static_cast<std::size_t>(n_done_));  // failed and pending skipped
  EXPECT_EQ(report.n_groups, smallSweep().size());
  const auto stored = storedResults();

  const auto jobs = readCsv(dir_ / "charts" / "jobs.csv");
  ASSERT_EQ(jobs.rows.size(), static_cast<std::size_t>(n_done_));
  for (std::size_t i = 0; i < jobs.rows.size(); ++i) {
    const nlohmann::json& r = stored.at(jobs.str(i, "job_id"));
    EXPECT_EQ(jobs.num(i, "n_fragments"), r["n_fragments"].get<double>());
    EXPECT_EQ(jobs.num(i, "largest_fragment_fraction"), r["largest_fragment_fraction"].get<double>());
    const double d_i = jobs.num(i, "block_diameter_m");
    EXPECT_DOUBLE_EQ(jobs.num(i, "froude"), 2.0 * jobs.num(i, "drop_height_m") / d_i);
    EXPECT_NEAR(jobs.num(i, "relative_breakage"), independentBr(r, d_i), 1e-9);
    EXPECT_DOUBLE_EQ(jobs.num(i, "H_over_d50"), jobs.num(i, "drop_height_m") / jobs.num(i, "d50_m"));
    // Seeds as "0x" text (no spreadsheet rounds them), the replicate index and the model version.
    const std::string hex = jobs.str(i, "seed_hex");
    ASSERT_EQ(hex.rfind("0x", 0), 0u) << hex;
    const auto [seed, replicate] = storedSeedAndReplicate(jobs.str(i, "job_id"));
    EXPECT_EQ(std::stoull(hex.substr(2), nullptr, 16), seed);
    EXPECT_EQ(jobs.str(i, "replicate"), std::to_string(replicate));
    EXPECT_EQ(jobs.str(i, "model_version"), "synthetic");
    // Resolved mass: the result's key where the engine wrote it, else 1 - fines fraction.
    double fragments_kg = 0.0;
    for (const auto& f : r["fragments"]) fragments_kg += f["mass_kg"].get<double>();
    const double fines_kg = r["fines_mass_kg"].get<double>();
    EXPECT_NEAR(jobs.num(i, "resolved_mass_fraction"),
                r.value("resolved_mass_fraction", fragments_kg / (fragments_kg + fines_kg)), 1e-14);
    EXPECT_EQ(jobs.num(i, "d50_resolved"), jobs.num(i, "d50_m") >= r["breakage"]["d_min_m"].get<double>() ? 1.0 : 0.0);
  }

  // Fig. 5: replicates share the stored psd sizes, so sizes are the stored ones and the mean is
  // the mean of the stored passing values.
  std::map<std::pair<double, double>, std::vector<const nlohmann::json*>> by_point;
  for (std::size_t i = 0; i < jobs.rows.size(); ++i) {
    by_point[{jobs.num(i, "block_diameter_m"), jobs.num(i, "drop_height_m")}].push_back(&stored.at(jobs.str(i, "job_id")));
  }
  const auto fig5 = readCsv(dir_ / "charts" / "fig5_psd.csv");
  std::map<std::pair<double, double>, std::size_t> k_of;
  for (std::size_t row = 0; row < fig5.rows.size(); ++row) {
    const std::pair<double, double> key{fig5.num(row, "block_diameter_m"), fig5.num(row, "drop_height_m")};
    const auto& reps = by_point.at(key);
    const std::size_t k = k_of[key]++;
    double sum = 0.0, lo = 2.0, hi = -1.0;
    for (const auto* r : reps) {
      ASSERT_EQ(fig5.num(row, "size_m"), (*r)["psd"][k]["size_m"].get<double>());
      const double p = (*r)["psd"][k]["passing"].get<double>();
      sum += p;
      lo = std::min(lo, p);
      hi = std::max(hi, p);
    }
    EXPECT_NEAR(fig5.num(row, "passing_fraction_mean"), sum / static_cast<double>(reps.size()), 1e-15);
    EXPECT_EQ(fig5.num(row, "passing_fraction_min"), lo);
    EXPECT_EQ(fig5.num(row, "passing_fraction_max"), hi);
    EXPECT_EQ(fig5.num(row, "n_replicates"), static_cast<double>(reps.size()));
  }
  EXPECT_EQ(fig5.rows.size(), smallSweep().size() * 40);

  // Both readings of B_r: the charted one is the paper band (default); with the same lower limit B is
  // the same integral and only B_p differs, 2.4464 (band 0.05-0.15) against 1.5528 (fractal, 2.5).
  for (std::size_t i = 0; i < jobs.rows.size(); ++i) {
    const double paper = jobs.num(i, "relative_breakage_paper_band");
    EXPECT_EQ(jobs.num(i, "relative_breakage"), paper);
    EXPECT_NEAR(jobs.num(i, "relative_breakage_fractal"), paper * 2.4464 / 1.5528, 1e-3 * paper + 1e-12);
  }
  // Fig. 6: replicate mean/min/max of the per-job values; B_r grows with H for every size.
  const auto fig6 = readCsv(dir_ / "charts" / "fig6_relative_breakage.csv");
  ASSERT_EQ(fig6.rows.size(), smallSweep().size());
  std::map<double, double> last_br;
  for (std::size_t row = 0; row < fig6.rows.size(); ++row) {
    const double d = fig6.num(row, "block_diameter_m"), h = fig6.num(row, "drop_height_m");
    double sum = 0.0, n = 0.0, lo = 9.0, hi = -9.0, resolved = 0.0, d50_resolved = 0.0;
    for (std::size_t i = 0; i < jobs.rows.size(); ++i) {
      if (jobs.num(i, "block_diameter_m") != d || jobs.num(i, "drop_height_m") != h) continue;
      resolved += jobs.num(i, "resolved_mass_fraction");
      d50_resolved += jobs.num(i, "d50_resolved");
      const double br = jobs.num(i, "relative_breakage");
      sum += br;
      n += 1.0;
      lo = std::min(lo, br);
      hi = std::max(hi, br);
    }
    EXPECT_NEAR(fig6.num(row, "br_mean"), sum / n, 1e-14);
    EXPECT_NEAR(fig6.num(row, "br_paper_band_mean"), sum / n, 1e-14);
    EXPECT_GE(fig6.num(row, "br_fractal_mean"), fig6.num(row, "br_paper_band_mean"));
    EXPECT_NEAR(fig6.num(row, "resolved_mass_fraction_mean"), resolved / n, 1e-14);
    EXPECT_EQ(fig6.num(row, "d50_resolved_replicates"), d50_resolved);
    EXPECT_EQ(fig6.num(row, "br_min"), lo);
    EXPECT_EQ(fig6.num(row, "br_max"), hi);
    EXPECT_DOUBLE_EQ(fig6.num(row, "froude"), 2.0 * h / d);
    if (last_br.count(d)) {
      EXPECT_GT(fig6.num(row, "br_mean"), last_br[d]) << "d " << d << " h " << h;
    }
    last_br[d] = fig6.num(row, "br_mean");
  }
  EXPECT_TRUE(std::filesystem::exists(dir_ / "charts" / "fig5_psd.gp"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "charts" / "fig5_psd.png"));  // not rendered
}

TEST_F(ChartsFromStore, RendersPngSvgPdfWithGnuplot) {
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot not installed";
  const auto report = writeCharts(contentsOf(db_), dir_ / "charts", ChartOptions{});
  for (const char* stem : {"fig5_psd", "fig6a_br_froude", "fig6b_br_length"}) {
    for (const char* ext : {".png", ".svg", ".pdf"}) {
      const auto f = dir_ / "charts" / (std::string(stem) + ext);
      ASSERT_TRUE(std::filesystem::exists(f)) << f;
      EXPECT_GT(std::filesystem::file_size(f), 5000u) << f;
    }
  }
  std::ifstream png(dir_ / "charts" / "fig5_psd.png", std::ios::binary);
  char sig[8] = {};
  png.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  EXPECT_EQ(report.files.size(), 9u + 12u);  // 4 CSVs, 4 scripts, charts.json; 4 figures x 3 formats
}

TEST_F(ChartsFromStore, MissingGnuplotFailsFastWithAClearMessage) {
  ::setenv("ROCKSWEEP_GNUPLOT", (dir_ / "no-such-gnuplot").c_str(), 1);
  try {
    writeCharts(contentsOf(db_), dir_ / "charts", ChartOptions{});
    ADD_FAILURE() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ROCKSWEEP_GNUPLOT"), std::string::npos) << e.what();
  }
  ::unsetenv("ROCKSWEEP_GNUPLOT");
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", dir_.c_str(), 1);
  try {
    writeCharts(contentsOf(db_), dir_ / "charts", ChartOptions{});
    ADD_FAILURE() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot not found"), std::string::npos) << e.what();
  }
  ::setenv("PATH", path.c_str(), 1);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "charts"));  // failed before writing anything
}

TEST_F(ChartsFromStore, SkipsUnfinishedAndFailedJobs) {
  const StoreAnalysis a = analyseStore(contentsOf(db_), UltimateCurve{});
  EXPECT_EQ(a.jobs.size(), static_cast<std::size_t>(n_done_));
  EXPECT_EQ(a.skipped_failed, 1u);  // done, result status "failed"
  EXPECT_EQ(a.jobs_by_state.at("done"), static_cast<std::size_t>(n_done_) + 1);
  EXPECT_EQ(a.jobs_by_state.at("failed"), 1u);
  EXPECT_EQ(a.jobs_by_state.at("pending"), 1u);
  EXPECT_EQ(a.scene_variants, 1u);
}

TEST_F(ChartsFromStore, FractalUltimateCurveIsSelectable) {
  UltimateCurve u;
  u.kind = UltimateCurve::Kind::kFractal;
  const StoreAnalysis paper = analyseStore(contentsOf(db_), UltimateCurve{});
  const StoreAnalysis frac = analyseStore(contentsOf(db_), u);
  ASSERT_EQ(paper.jobs.size(), frac.jobs.size());
  EXPECT_NEAR(frac.jobs[0].breakage.breakage_potential, (1.0 - std::pow(0.05, 0.5)) / 0.5, 1e-6);
  EXPECT_DOUBLE_EQ(frac.jobs[0].breakage.breakage, paper.jobs[0].breakage.breakage);  // same [d_m, d_M]
}

// CSV hygiene (charts format 2): every column of every CSV has its unit in charts.json, the
// names carry theirs where there is one, and no column keeps a version-1 name.
TEST_F(ChartsFromStore, EveryCsvColumnHasAUnitInChartsJson) {
  ChartOptions o;
  o.render = false;
  writeCharts(contentsOf(db_), dir_ / "charts", o);
  const auto meta = nlohmann::json::parse(std::ifstream(dir_ / "charts" / "charts.json"));
  EXPECT_EQ(meta.at("format_version"), kChartsFormatVersion);
  EXPECT_EQ(meta.at("model_versions"), nlohmann::json::array({"synthetic"}));
  for (const char* file : {"jobs.csv", "fig5_psd.csv", "fig6_relative_breakage.csv"}) {
    const auto csv = readCsv(dir_ / "charts" / file);
    const auto& units = meta.at("csv_units").at(file);
    EXPECT_EQ(units.size(), csv.column.size()) << file;
    for (const auto& column : csv.column) {
      const std::string& name = column.first;
      ASSERT_TRUE(units.contains(name)) << file << ": column " << name << " has no unit";
      const std::string u = units.at(name);
      if (u == "m") {
        EXPECT_TRUE(name.size() > 2 && name.compare(name.size() - 2, 2, "_m") == 0) << name << " is in m";
      }
      for (const char* old_name : {"characteristic_length", "passing_mean", "length_mean", "seed"})
        EXPECT_NE(name, old_name) << file;
    }
  }
}

TEST(StoreReader, BadStoresAreInputErrors) {
  const auto dir = freshTempDir("bad-stores");
  EXPECT_THROW(analyseStore(contentsOf(dir / "missing.db"), UltimateCurve{}), common::InputError);
  { std::ofstream(dir / "garbage.db") << "this is not sqlite"; }
  EXPECT_THROW(analyseStore(contentsOf(dir / "garbage.db"), UltimateCurve{}), common::InputError);
  testing::createStore(dir / "empty.db");
  EXPECT_THROW(analyseStore(contentsOf(dir / "empty.db"), UltimateCurve{}), common::InputError);  // no jobs
  {
    SQLite::Database db((dir / "v2.db").string(), SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    db.exec("PRAGMA user_version = 99");
  }
  try {
    analyseStore(contentsOf(dir / "v2.db"), UltimateCurve{});
    ADD_FAILURE();
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("schema version 99"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(StoreReader, VolumeBlocksAndSweepFilter) {
  const auto dir = freshTempDir("volume-blocks");
  testing::createStore(dir / "s.db");
  {
    SQLite::Database db((dir / "s.db").string(), SQLite::OPEN_READWRITE);
    nlohmann::json scene = testing::syntheticScene(1.0, 10.0, 3, 0.05);
    scene["block"] = {{"volume_m3", 4.0}};
    const double d = std::cbrt(6.0 * 4.0 / M_PI);
    db.exec("INSERT INTO jobs(job_id,scene_json,model_version,seed,state) VALUES('a','" + scene.dump() + "','v',3,'done')");
    db.exec("INSERT INTO results(job_id, result_json) VALUES('a','" + testing::syntheticResult(d, 10.0, 3, 0.05).dump() + "')");
    db.exec("INSERT INTO sweeps(sweep_id, name, spec_json, spec_hash) VALUES(5,'five','{}','h5'), (6,'six','{}','h6')");
    db.exec("INSERT INTO sweep_jobs(sweep_id, job_id, params_json) VALUES(5,'a','{}')");
    db.exec("INSERT INTO sweep_jobs(sweep_id, job_id, params_json) VALUES(6,'a','{}')");  // same job in two sweeps: read once
  }
  const auto all = analyseStore(contentsOf(dir / "s.db"), UltimateCurve{});
  ASSERT_EQ(all.jobs.size(), 1u);
  EXPECT_NEAR(all.jobs[0].block_diameter_m, std::cbrt(24.0 / M_PI), 1e-12);
  EXPECT_EQ(analyseStore(contentsOf(dir / "s.db", 6), UltimateCurve{}).jobs.size(), 1u);
  EXPECT_THROW(contentsOf(dir / "s.db", 7), common::InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rocksweep::results
