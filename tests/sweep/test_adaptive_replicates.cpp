// Replicates by precision: the decision rule, a sweep over a synthetic quantity of known spread
// (the engine replaced by a fake job), identity across worker counts, shards and SIGKILL + resume,
// and what `status` reports.
#include "support/sweep_plans.hpp"

#include <rocksweep/sweep/adaptive_replicates.hpp>
#include <rocksweep/results/interval.hpp>
#include <rocksweep/sweep/run_sweep.hpp>
#include <rocksweep/sweep/shard.hpp>
#include <rocksweep/sweep/status.hpp>
#include <rocksweep/sweep/store_merge.hpp>

#include <rocksweep/common/input_error.hpp>

#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Statement.h>
#include <gtest/gtest.h>

#include "support/store_rows.hpp"

#include <cmath>
#include <csignal>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

using namespace rocksweep::sweep;
using namespace rocksweep::testing;
using nlohmann::json;
using rocksweep::common::InputError;

namespace {

constexpr double kTarget = 0.02;

// value ~ N(1, sigma^2) with sigma = drop_height_m / 100, drawn from the job's seed (Box-Muller on
// raw bits, so bit-identical everywhere).
json noisyResult(const json& scene, int sleep_ms) {
  if (sleep_ms) std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms));
  std::mt19937_64 rng(scene.at("seed").get<std::uint64_t>());
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53, u2 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  return {{"status", "ok"}, {"value", 1.0 + scene.at("drop_height_m").get<double>() / 100.0 * z}};
}

json adaptiveSpec(const std::string& name, std::int64_t min = 3, std::int64_t max = 30) {
  return {{"name", name},
          {"base_scene",
           {{"materials", {{"rock", rockMaterial()}}},
            {"block", {{"diameter_m", 1}}},
            {"breakage", rocksweep::testing::table2Breakage({{"d_min_fraction", 0.2}})}}},
          // sigma 0.005, 0.03, 0.06, 0.3: SE 0.02 needs about 1, 3, 9 and 225 replicates
          {"parameters", json::array({{{"path", "drop_height_m"}, {"values", {0.5, 3, 6, 30}}}})},
          {"replicates", {{"min", min}, {"max", max}, {"target", {{"quantity", "result.value"}, {"standard_error", kTarget}}}}}};
}

std::filesystem::path writeSpec(const TempDir& dir, const json& spec) {
  std::ofstream(dir / "spec.json") << spec.dump();
  return dir / "spec.json";
}

int run(const std::filesystem::path& spec, const std::filesystem::path& db, int workers, int sleep_ms = 0,
        std::optional<Shard> shard = std::nullopt) {
  RunSweepOptions o;
  o.spec_path = spec;
  o.db_path = db;
  o.workers = workers;
  o.quiet = true;
  o.shard = shard;
  o.job = [sleep_ms](const json& scene) { return noisyResult(scene, sleep_ms); };
  std::ostringstream out, err;
  return runSweep(o, out, err);
}

std::vector<std::string> rows(const std::filesystem::path& db) { return rocksweep::testing::storeRows(db); }

// Per drop height: the values of its replicates 0..n-1, in replicate order.
std::map<double, std::vector<double>> valuesByPoint(const std::filesystem::path& db) {
  SQLite::Database d(db.string(), SQLite::OPEN_READONLY);
  SQLite::Statement q(d,
                      "SELECT json_extract(s.params_json, '$.drop_height_m'), json_extract(s.params_json, '$.replicate'), "
                      "json_extract(r.result_json, '$.value') FROM sweep_jobs s JOIN results r USING(job_id) ORDER BY 1, 2");
  std::map<double, std::vector<double>> out;
  while (q.executeStep()) {
    auto& v = out[q.getColumn(0).getDouble()];
    EXPECT_EQ(q.getColumn(1).getInt64(), static_cast<std::int64_t>(v.size())) << "replicates are 0..n-1 without gaps";
    v.push_back(q.getColumn(2).getDouble());
  }
  return out;
}

}  // namespace

TEST(AdaptiveReplicates, RuleStopsAtTheTargetOrTheMaximumAndGrowsAtMostTwofold) {
  const ReplicateTarget t{3, 20, "result.value", 0.1, std::nullopt};
  EXPECT_EQ(replicatesNeeded(t, 0, {}), 3);
  EXPECT_EQ(replicatesNeeded(t, 3, {1.0, 1.01, 0.99}), 3);               // SE 0.006: met
  EXPECT_EQ(replicatesNeeded(t, 3, {0.0, 1.0, 2.0}), 6);                 // s = 1: needs 100, at most twice 3
  EXPECT_EQ(replicatesNeeded(t, 6, {0.6, 0.8, 1.0, 1.2, 1.4, 0.8}), 9);  // s = 0.294: (s / 0.1)^2 = 8.7
  EXPECT_EQ(replicatesNeeded(t, 20, {0.0, 10.0}), 20);                   // at the maximum
  EXPECT_EQ(replicatesNeeded(t, 4, {1.0}), 5);                           // 3 failed: one more until two values
  EXPECT_EQ(replicatesNeeded(t, 19, {0.0, 1.0, 2.0}), 20);               // never beyond the maximum
  EXPECT_TRUE(std::isinf(standardError({1.0})));
  EXPECT_DOUBLE_EQ(standardError({1.0, 3.0}), 1.0);  // s = sqrt(2), / sqrt(2)
}

TEST(AdaptiveReplicates, SpecIsValidatedAndShardsKeepTheTarget) {
  auto spec = adaptiveSpec("v", 5, 4);
  try {
    planSweep(spec, ".");
    ADD_FAILURE() << "max < min accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.jsonPath(), "$.replicates.max");
  }
  spec = adaptiveSpec("v");
  spec["replicates"]["target"]["quantity"] = "br";
  spec["base_scene"].erase("block");
  spec["base_scene"]["particles"] = json::array({{{"position_m", {0, 0, 0}}, {"radius_m", 0.01}}});
  try {
    planSweep(spec, ".");
    ADD_FAILURE() << "br on a scene without a block accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.jsonPath(), "$.replicates.target.quantity");
  }
  spec = adaptiveSpec("v");
  spec["replicates"]["min"] = 1;  // a standard error needs two values
  EXPECT_THROW(planSweep(spec, "."), InputError);
  const auto plan = planSweep(adaptiveSpec("v"), ".");
  EXPECT_EQ(plan.jobs.size(), 12u);  // 4 points x min 3
  ASSERT_TRUE(plan.adaptive.has_value());
  const auto r5 = plan.make_replicate(1, 5);
  EXPECT_EQ(r5.params["replicate"], 5);
  EXPECT_EQ(plan.make_replicate(1, 2).job_id, plan.jobs[5].job_id) << "replicate r is the same job however it is planned";
  EXPECT_TRUE(shardOf(plan, Shard{2, 2}).adaptive.has_value());
}

TEST(AdaptiveReplicates, KnownSpreadStopsAtTheTargetAndIsTheSameOnOneOrFourWorkersAndInShards) {
  TempDir dir;
  const auto spec = writeSpec(dir, adaptiveSpec("known"));
  ASSERT_EQ(run(spec, dir / "w1.db", 1), 0);
  const auto values = valuesByPoint(dir / "w1.db");
  ASSERT_EQ(values.size(), 4u);
  const ReplicateTarget t{3, 30, "result.value", kTarget, std::nullopt};
  for (const auto& [h, v] : values) {
    const auto n = static_cast<std::int64_t>(v.size());
    // Stopped exactly where the rule says: met (or at max) now, and every earlier decision point
    // asked for more.
    EXPECT_EQ(replicatesNeeded(t, n, v), n) << "h " << h;
    EXPECT_TRUE(standardError(v) <= kTarget || n == 30) << "h " << h;
  }
  EXPECT_EQ(values.at(0.5).size(), 3u) << "sigma 0.005: the first 3 already meet 0.02";
  // sigma 0.03 and 0.06 need about 3 and 9 replicates: between them more than the minimum (which
  // of the two gets them depends on the draws from the jobs' seeds, i.e. on the scenes).
  EXPECT_GT(values.at(3).size() + values.at(6).size(), 6u) << "no point got replicates beyond the minimum";
  EXPECT_LT(values.at(6).size(), 30u);
  EXPECT_LE(standardError(values.at(6)), kTarget);
  EXPECT_EQ(values.at(30).size(), 30u) << "sigma 0.3 would need ~225: stops at max";
  EXPECT_GT(standardError(values.at(30)), kTarget);

  ASSERT_EQ(run(spec, dir / "w4.db", 4), 0);
  EXPECT_EQ(rows(dir / "w4.db"), rows(dir / "w1.db"));
  ASSERT_EQ(run(spec, dir / "s1.db", 2, 0, Shard{1, 2}), 0);
  ASSERT_EQ(run(spec, dir / "s2.db", 2, 0, Shard{2, 2}), 0);
  std::string warnings;
  const auto merged = mergeStores(dir / "merged.db", {dir / "s1.db", dir / "s2.db"}, false, warnings);
  EXPECT_EQ(merged.pending, 0u);
  EXPECT_EQ(rows(dir / "merged.db"), rows(dir / "w1.db"));

  // status: one point short, at the maximum.
  const auto s = storeStatus(dir / "w1.db");
  const auto& r = s["sweeps"][0]["replicates"];
  EXPECT_EQ(r["points"], 4);
  EXPECT_EQ(r["met"], 3);
  ASSERT_EQ(r["short"].size(), 1u);
  EXPECT_EQ(r["short"][0]["params"]["drop_height_m"], 30);
  EXPECT_TRUE(r["short"][0]["at_max"].get<bool>());
  EXPECT_NE(formatStatus(s).find("4 points, 3 met, 1 at the maximum without meeting it, 0 still short"), std::string::npos)
      << formatStatus(s);
}

TEST(AdaptiveReplicates, SigkillAtRandomPointsThenResumeEqualsUninterruptedRun) {
  TempDir dir;
  const auto spec = writeSpec(dir, adaptiveSpec("killed", 3, 12));
  ASSERT_EQ(run(spec, dir / "clean.db", 2), 0);
  const auto expected = rows(dir / "clean.db");
  std::mt19937_64 rng(20261216);
  int kills = 0;
  for (int k = 0; k < 8; ++k) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) _exit(run(spec, dir / "killed.db", 2, 4));  // 4 ms jobs: ~70 ms for the whole sweep
    std::this_thread::sleep_for(std::chrono::microseconds(2000 + rng() % 30000));
    kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    kills += WIFSIGNALED(status) ? 1 : 0;
  }
  ASSERT_EQ(run(spec, dir / "killed.db", 1), 0);
  EXPECT_EQ(rows(dir / "killed.db"), expected);
  EXPECT_GE(kills, 4) << "most runs should have been killed mid-way";
  RecordProperty("kills", kills);
}

// Issue 24: three unbroken blocks (B_r 0, 0, 0) have a standard error of 0 and say nothing of the
// spread; identical values never meet a target by themselves.
TEST(AdaptiveReplicates, IdenticalValuesNeverMeetAStandardErrorTarget) {
  const ReplicateTarget t{3, 20, "br", 0.05, std::nullopt};
  EXPECT_GT(replicatesNeeded(t, 3, {0.0, 0.0, 0.0}), 3);
  EXPECT_GT(replicatesNeeded(t, 3, {0.27, 0.27, 0.27}), 3);
  EXPECT_EQ(replicatesNeeded(t, 20, {0.0, 0.0, 0.0}), 20);  // at max it stops, saying why
  EXPECT_NE(decideReplicates(t, 20, {{0.0, {}}, {0.0, {}}}).reason.find("at max"), std::string::npos);
}

namespace {

ReplicateTarget incidenceTarget(std::int64_t min, std::int64_t max, double half_width, double se) {
  ReplicateTarget t{min, max, "br", se, parseIncidence({{"half_width", half_width}})};  // the schema's defaults
  return t;
}

// n Bernoulli(p) outcomes; a fragmented one has B_r ~ U(0.15, 0.35).
std::vector<ReplicateOutcome> bernoulli(std::mt19937_64& rng, std::size_t n, double p) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<ReplicateOutcome> out;
  for (std::size_t i = 0; i < n; ++i) {
    const bool broke = u(rng) < p;
    out.push_back({broke ? 0.15 + 0.2 * u(rng) : 0.0, broke});
  }
  return out;
}

// Runs the rule as the job source does: start at min, add what it asks until it stops.
std::int64_t replicatesTaken(const ReplicateTarget& t, const std::vector<ReplicateOutcome>& pool) {
  std::int64_t n = t.min;
  for (;;) {
    const std::int64_t need = decideReplicates(t, n, std::vector<ReplicateOutcome>(pool.begin(), pool.begin() + n)).needed;
    if (need <= n) return n;
    n = need;
  }
}

}  // namespace

TEST(AdaptiveReplicates, TwoOutcomeRuleNeverStopsBelowItsMinimumOnIdenticalOutcomes) {
  const ReplicateTarget t = incidenceTarget(10, 60, 0.2, 0.02);
  for (std::int64_t n = 0; n < 10; ++n) {
    std::vector<ReplicateOutcome> none(static_cast<std::size_t>(n), {0.0, false});
    std::vector<ReplicateOutcome> all(static_cast<std::size_t>(n), {0.27, true});
    EXPECT_EQ(decideReplicates(t, n, none).needed, 10) << n;
    EXPECT_EQ(decideReplicates(t, n, all).needed, 10) << n;
  }
  // 0 of 10 fragmented: Wilson [0, 0.278], half-width 0.139 <= 0.2, and no standard error needed.
  const auto d = decideReplicates(t, 10, std::vector<ReplicateOutcome>(10, {0.0, false}));
  EXPECT_EQ(d.needed, 10);
  EXPECT_NE(d.reason.find("incidence 0/10"), std::string::npos) << d.reason;
  // 10 of 10 with identical B_r: the incidence is met, the standard error of B_r given
  // fragmentation is not (zero spread is not a measurement).
  EXPECT_GT(decideReplicates(t, 10, std::vector<ReplicateOutcome>(10, {0.27, true})).needed, 10);
}

TEST(AdaptiveReplicates, TwoOutcomeRuleStopsWhereTheIncidenceIntervalMeetsItsTarget) {
  const ReplicateTarget t = incidenceTarget(10, 200, 0.1, 1.0);  // the B_r target never binds
  std::mt19937_64 rng(24);
  for (const double p : {0.05, 0.3, 0.5, 0.8}) {
    for (int trial = 0; trial < 20; ++trial) {
      const auto pool = bernoulli(rng, 200, p);
      const std::int64_t n = replicatesTaken(t, pool);
      std::size_t k = 0;
      for (std::int64_t i = 0; i < n; ++i) k += *pool[static_cast<std::size_t>(i)].fragmented ? 1 : 0;
      const auto w = rocksweep::results::wilsonInterval(k, static_cast<std::size_t>(n), 0.95);
      if (n < t.max) {
        EXPECT_LE(0.5 * (w.high - w.low), 0.1 + 1e-12) << "p " << p << " n " << n;
      }
      // Never more than twice what the worst case (p = 1/2) needs: z^2 / (4 h^2) = 97.
      EXPECT_LE(n, 2 * 97) << "p " << p;
    }
  }
}

TEST(AdaptiveReplicates, TwoOutcomeRuleRequiresTheStandardErrorGivenFragmentationOnceEnoughBroke) {
  ReplicateTarget t = incidenceTarget(10, 100, 0.5, 0.005);  // incidence always met at n >= 10
  // 5 of 10 fragmented with B_r spread 0.1: SE given fragmentation ~0.045 > 0.005.
  std::vector<ReplicateOutcome> o;
  for (int i = 0; i < 10; ++i) o.push_back(i % 2 ? ReplicateOutcome{0.1 + 0.05 * i, true} : ReplicateOutcome{0.0, false});
  const auto d = decideReplicates(t, 10, o);
  EXPECT_GT(d.needed, 10);
  EXPECT_NE(d.reason.find("given fragmentation not met"), std::string::npos) << d.reason;
  t.incidence->min_fragmented = 6;  // too few fragmented for the standard error to be required
  EXPECT_EQ(decideReplicates(t, 10, o).needed, 10);
}
