// The run cache of the held-out validation (studies/run_cache.hpp), on rigged outcomes: an
// interrupted study resumes running each job exactly once over all attempts and reports what an
// uninterrupted one reports (its CPU sums included, once every run is cached); a row of another
// model version is never used; a file that is not a run cache is refused, naming the option, and
// left byte for byte as it was; every double of an outcome round-trips.
#include <rocksweep/studies/run_cache.hpp>

#include <rocksweep/common/canonical_json.hpp>
#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/engine/version.hpp>
#include <rocksweep/studies/held_out.hpp>

#include <gtest/gtest.h>

#include "support/files.hpp"
#include "support/held_out_rig.hpp"
#include "support/temp_dir.hpp"

#include <SQLiteCpp/Database.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;
using namespace rocksweep::studies;
using namespace rocksweep::testing;

namespace {

// The rigged engine, counting the scenes it returned an outcome for; after `fail_after` outcomes
// every further call throws, as a killed process stops (the runs in flight still finish).
class CountingRig {
 public:
  explicit CountingRig(long fail_after = -1) : fail_after_(fail_after) {}
  std::function<json(const json&)> run() {
    return [this](const json& scene) {
      {
        const std::lock_guard lock(mutex_);
        if (fail_after_ >= 0 && returned_ >= fail_after_) throw std::runtime_error("killed");
      }
      json r = rigged(scene);
      const std::lock_guard lock(mutex_);
      ++calls_[rocksweep::common::canonicalDump(scene)];
      ++returned_;
      return r;
    };
  }
  long returned() const { return returned_; }
  const std::map<std::string, int>& calls() const { return calls_; }

 private:
  long fail_after_;
  long returned_ = 0;
  std::map<std::string, int> calls_;
  std::mutex mutex_;
};

// Selection 2 sets x 3 cases x 10 seeds, predictions 4 (set, case) pairs x 10, the lab set 3 x 5 and
// the resolution check 3 x 4: 127 runs, no two of the same scene.
Protocol cacheProtocol() {
  json doc = protocolDoc({1e-5, 2e-5}, 10, 10, 0);
  doc["lab_set"] = {
      {"name", "lab"}, {"set", {{"breakage.selection_S_kg_J", 0.002}, {"breakage.t10_max_pct", 47.5}}}, {"seeds_per_case", 5}};
  doc["resolution"] = {{"seeds_per_case", 4}};
  return protocolFromJson(doc, 3, "");
}

HeldOutOptions cached(CountingRig& rig, const fs::path& cache, const std::string& commit) {
  HeldOutOptions o = rigOptions(rig.run());
  o.cache = cache;
  o.source_commit = commit;
  return o;
}

// The report without what differs between two runs of one study: the measured times (wall and
// CPU), the cache's counts and the commit of the binary that wrote it (the attempts here name
// different ones).
json comparable(json j) {
  if (j.is_object()) {
    for (const char* k : {"wall_s", "cpu_s", "cpu_s_per_run", "selection_cpu_s", "half_d_min_cpu_s", "cached_runs", "run_commits",
                          "source_commit"})
      j.erase(k);
    for (auto& [k, v] : j.items()) v = comparable(v);
  } else if (j.is_array()) {
    for (auto& v : j) v = comparable(v);
  }
  return j;
}

std::string refusal(const fs::path& cache, const std::string& option = "--cache") {
  CountingRig rig;
  HeldOutOptions o = cached(rig, cache, "c");
  o.cache_option = option;
  try {
    runHeldOut(file3(), cacheProtocol(), o);
  } catch (const rocksweep::common::InputError& e) {
    EXPECT_EQ(rig.returned(), 0) << "refused before any run";
    return e.what();
  }
  return "accepted";
}

bool sameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

}  // namespace

TEST(RunCache, AnOutcomeRoundTripsEveryDoubleBitForBit) {
  RunOutcome o;
  o.ok = true;
  o.failure = "diverged: \"energy\" blow-up";
  o.fragmented = true;
  o.survival_ratio = 0.1 + 0.2;  // 0.30000000000000004
  o.count = std::numeric_limits<double>::quiet_NaN();
  o.largest_m3 = std::numeric_limits<double>::denorm_min();
  o.curve = {1.0 / 3.0,
             -0.0,
             std::numeric_limits<double>::infinity(),
             -std::numeric_limits<double>::infinity(),
             std::numeric_limits<double>::max(),
             4.35e-5};
  o.cpu_s = 12.345678901234567;
  auto check = [&](const RunOutcome& r) {
    EXPECT_EQ(r.ok, o.ok);
    EXPECT_EQ(r.failure, o.failure);
    EXPECT_EQ(r.fragmented, o.fragmented);
    EXPECT_TRUE(sameBits(r.survival_ratio, o.survival_ratio));
    EXPECT_TRUE(std::isnan(r.count));
    EXPECT_TRUE(sameBits(r.largest_m3, o.largest_m3));
    ASSERT_EQ(r.curve.size(), o.curve.size());
    for (std::size_t k = 0; k < o.curve.size(); ++k) EXPECT_TRUE(sameBits(r.curve[k], o.curve[k])) << k;
    EXPECT_TRUE(sameBits(r.cpu_s, o.cpu_s));
  };
  check(outcomeFromJson(json::parse(outcomeJson(o).dump())));
  EXPECT_THROW(outcomeFromJson(json::parse(R"({"ok": true})")), std::runtime_error);
  // Through the file: stored, found, of the commit that ran it.
  TempDir dir;
  {
    RunCache cache(dir / "runs.db", "--cache");
    EXPECT_FALSE(cache.find("k1").has_value());
    cache.put("k1", o, "abc");
    EXPECT_EQ(cache.size(), 1u);
  }
  RunCache again(dir / "runs.db", "--cache");
  const auto hit = again.find("k1");
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->source_commit, "abc");
  check(hit->outcome);
}

TEST(RunCache, TheKeyFollowsTheSceneTheCaseTheShareAndNothingElse) {
  const json scene = heldOutCaseScene(rockfallBase(), json::object(), threeCases()[0], 7);
  const json c = threeCases()[0];
  const std::string key = runCacheKey(scene, c, 0.8);
  EXPECT_EQ(key.size(), 64u);
  json seed = scene;
  seed["seed"] = 8;
  EXPECT_NE(runCacheKey(seed, c, 0.8), key);
  json threshold = c;
  threshold["min_measured_volume_m3"] = 0.002;
  EXPECT_NE(runCacheKey(scene, threshold, 0.8), key) << "the case sets the counting threshold";
  EXPECT_NE(runCacheKey(scene, c, 0.7), key);
  json same = scene;
  same["drop_height_m"] = 10.0;  // 10 and 10.0 are one value (canonical JSON)
  EXPECT_EQ(runCacheKey(same, c, 0.8), key);
}

TEST(RunCache, AnInterruptedStudyResumesRunningEachJobOnceAndReportsAsAnUninterruptedOne) {
  const Protocol p = cacheProtocol();
  CountingRig reference;
  const json clean = runHeldOut(file3(), p, rigOptions(reference.run()));
  const auto jobs = clean["cost"]["runs"].get<long>();
  ASSERT_EQ(static_cast<long>(reference.calls().size()), jobs) << "no two jobs of this study share a scene";
  EXPECT_EQ(clean["cost"]["cached_runs"], 0);
  EXPECT_EQ(clean["cost"]["run_commits"], json({{"unknown", jobs}}));

  // Killed twice: in the selection runs, then in the predictions; the third attempt finishes.
  TempDir dir;
  const fs::path db = dir / "runs.db";
  CountingRig first(25), second(60), third;
  EXPECT_THROW(runHeldOut(file3(), p, cached(first, db, "commit-1")), std::runtime_error);
  EXPECT_THROW(runHeldOut(file3(), p, cached(second, db, "commit-2")), std::runtime_error);
  std::size_t cached_events = 0, started = 0;
  HeldOutOptions last = cached(third, db, "commit-3");
  last.progress = [&](const RunEvent& e) {
    cached_events += e.cached ? 1 : 0;
    started += e.finished ? 0 : 1;
  };
  const json resumed = runHeldOut(file3(), p, last);
  rocksweep::common::validateAgainstSchema(resumed, "held_out_report");

  std::map<std::string, int> all = first.calls();
  for (const auto* rig : {&second, &third})
    for (const auto& [scene, n] : rig->calls()) all[scene] += n;
  ASSERT_EQ(all.size(), reference.calls().size());
  for (const auto& [scene, n] : all) {
    EXPECT_EQ(n, 1) << "run " << n << " times over the attempts: " << scene;
    EXPECT_TRUE(reference.calls().count(scene)) << "a scene the uninterrupted study does not run: " << scene;
  }
  EXPECT_GE(first.returned(), 25);
  EXPECT_GT(third.returned(), 0);
  EXPECT_EQ(first.returned() + second.returned() + third.returned(), jobs);
  EXPECT_EQ(json::diff(comparable(clean), comparable(resumed)), json::array());
  EXPECT_NE(comparable(resumed), json::object()) << "the comparison compares something";
  EXPECT_EQ(resumed["cost"]["runs"], jobs);
  EXPECT_EQ(resumed["cost"]["cached_runs"], first.returned() + second.returned());
  EXPECT_EQ(resumed["cost"]["run_commits"],
            json({{"commit-1", first.returned()}, {"commit-2", second.returned()}, {"commit-3", third.returned()}}));
  EXPECT_EQ(static_cast<long>(cached_events), first.returned() + second.returned()) << "a cached run is reported finished";
  EXPECT_EQ(static_cast<long>(started), third.returned()) << "and never as started";

  // Everything cached: nothing runs, and the cost is the resumed report's to the last bit.
  CountingRig none(0);
  const json again = runHeldOut(file3(), p, cached(none, db, "commit-4"));
  EXPECT_EQ(none.returned(), 0);
  EXPECT_EQ(again["cost"]["cached_runs"], jobs);
  EXPECT_EQ(again["cost"]["run_commits"], resumed["cost"]["run_commits"]);
  json a = again, r = resumed;
  for (json* j : {&a, &r}) {
    (*j)["cost"].erase("wall_s");
    (*j)["cost"].erase("cached_runs");
    j->erase("source_commit");  // the binary that wrote the report
  }
  EXPECT_EQ(json::diff(r, a), json::array()) << "CPU sums of cached runs are those they took when they ran";
  const std::string md = heldOutMarkdown(again);
  EXPECT_NE(md.find(std::to_string(jobs) + " of the runs came from the run cache"), std::string::npos) << md;
  EXPECT_NE(md.find("`commit-2` " + std::to_string(second.returned())), std::string::npos) << md;
}

TEST(RunCache, ARowOfAnotherModelVersionIsNeverUsed) {
  const Protocol p = cacheProtocol();
  TempDir dir;
  const fs::path db = dir / "runs.db";
  CountingRig first;
  const json r1 = runHeldOut(file3(), p, cached(first, db, "c"));
  const auto jobs = r1["cost"]["runs"].get<long>();
  EXPECT_EQ(first.returned(), jobs);
  {
    SQLite::Database sql(db, SQLite::OPEN_READWRITE);
    EXPECT_EQ(sql.exec("UPDATE runs SET model_version = 'another " + std::string(rocksweep::engine::kModelVersion) + "'"), jobs);
  }
  CountingRig second;
  const json r2 = runHeldOut(file3(), p, cached(second, db, "c"));
  EXPECT_EQ(second.returned(), jobs) << "every run runs again";
  for (const auto& [scene, n] : second.calls()) EXPECT_EQ(n, 1) << scene;
  EXPECT_EQ(r2["cost"]["cached_runs"], 0);
  // The rows are of this version again: a third run takes every one from the cache.
  CountingRig third;
  EXPECT_EQ(runHeldOut(file3(), p, cached(third, db, "c"))["cost"]["cached_runs"], jobs);
  EXPECT_EQ(third.returned(), 0);
}

TEST(RunCache, AFileThatIsNotARunCacheIsRefusedNamingTheOptionAndLeftAsItWas) {
  TempDir dir;
  auto unchanged = [&](const fs::path& file, const std::string& expect, const std::string& option = "--cache") {
    const std::string before = readFile(file);
    const std::string why = refusal(file, option);
    EXPECT_EQ(why.rfind(option + ": ", 0), 0u) << why;
    EXPECT_NE(why.find(expect), std::string::npos) << why;
    EXPECT_EQ(readFile(file), before) << file << " was changed";
    for (const char* side : {"-wal", "-shm", "-journal"}) EXPECT_FALSE(fs::exists(file.string() + side)) << side;
  };
  // Garbage bytes.
  std::string garbage;
  for (int k = 0; k < 4096; ++k) garbage.push_back(static_cast<char>((k * 7919) % 251));
  writeFile(dir / "garbage.db", garbage);
  unchanged(dir / "garbage.db", "not a readable rocksweep run cache");
  unchanged(dir / "garbage.db", "not a readable rocksweep run cache", "--my-cache");
  // Another SQLite file (a sweep store, say).
  {
    SQLite::Database other(dir / "other.db", SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    other.exec("CREATE TABLE jobs(job_id TEXT PRIMARY KEY); INSERT INTO jobs VALUES('x')");
  }
  unchanged(dir / "other.db", "not a rocksweep run cache");
  // A run cache with a row that does not read, and one of a newer cache schema.
  {
    RunCache cache(dir / "damaged.db", "--cache");
    cache.put("k", RunOutcome{}, "c");
  }
  {
    SQLite::Database sql(dir / "damaged.db", SQLite::OPEN_READWRITE);
    sql.exec("UPDATE runs SET outcome_json = '{\"ok\": true}'");
  }
  unchanged(dir / "damaged.db", "the row of key k does not read");
  { RunCache cache(dir / "newer.db", "--cache"); }
  {
    SQLite::Database sql(dir / "newer.db", SQLite::OPEN_READWRITE);
    sql.exec("PRAGMA user_version = 2");
  }
  unchanged(dir / "newer.db", "newer than this rocksweep");
  fs::create_directory(dir / "folder.db");
  EXPECT_NE(refusal(dir / "folder.db").find("--cache: "), std::string::npos);
  EXPECT_NE(refusal(dir / "no/such/folder/runs.db").find("--cache"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "no"));
}

TEST(RunCache, TwoJobsOfOneSceneRunOnce) {
  // The lab set equal to candidate A (S = 1e-5), which predicts every case: the lab set's 5
  // prediction seeds per case are A's first 5, the same scenes.
  json doc = protocolDoc({1e-5, 2e-5}, 10, 10, 0);
  doc["lab_set"] = {{"name", "lab"}, {"set", {{"breakage.selection_S_kg_J", 1e-5}}}, {"seeds_per_case", 5}};
  const Protocol p = protocolFromJson(doc, 3, "");
  CountingRig plain;
  const json clean = runHeldOut(file3(), p, rigOptions(plain.run()));
  const auto jobs = clean["cost"]["runs"].get<long>();
  EXPECT_EQ(plain.returned(), jobs) << "without a cache every job runs";
  EXPECT_EQ(static_cast<long>(plain.calls().size()), jobs - 15);
  TempDir dir;
  CountingRig once;
  const json r = runHeldOut(file3(), p, cached(once, dir / "runs.db", "c"));
  EXPECT_EQ(once.returned(), jobs - 15);
  for (const auto& [scene, n] : once.calls()) EXPECT_EQ(n, 1) << scene;
  EXPECT_EQ(r["cost"]["cached_runs"], 15);
  EXPECT_EQ(r["cost"]["run_commits"], json({{"c", jobs}}));
  EXPECT_EQ(json::diff(comparable(clean), comparable(r)), json::array());
}
