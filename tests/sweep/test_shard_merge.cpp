// Shards (run --shard K/N), merging shard stores, and the network file-system check, with the
// engine replaced by a deterministic fake job so that these are fast unit tests.
#include "support/sweep_plans.hpp"

#include <rocksweep/sweep/job_id.hpp>
#include <rocksweep/sweep/network_fs.hpp>
#include <rocksweep/sweep/run_sweep.hpp>
#include <rocksweep/sweep/shard.hpp>
#include <rocksweep/sweep/store.hpp>
#include <rocksweep/sweep/store_merge.hpp>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/sha256.hpp>

#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Statement.h>
#include <gtest/gtest.h>

#include "support/store_rows.hpp"

#include <fstream>
#include <set>
#include <sstream>

using namespace rocksweep::sweep;
using namespace rocksweep::testing;
using nlohmann::json;
using rocksweep::common::InputError;

namespace {

json smallSpec(const std::string& name, int points, int replicates) {
  json values = json::array();
  for (int i = 0; i < points; ++i) values.push_back(1.0 + i);
  return {{"name", name},
          {"base_scene",
           {{"materials", {{"rock", rockMaterial()}}},
            {"block", {{"diameter_m", 1}}},
            {"breakage", rocksweep::testing::table2Breakage({{"d_min_fraction", 0.2}})}}},
          {"parameters", json::array({{{"path", "drop_height_m"}, {"values", values}}})},
          {"replicates", replicates}};
}

std::filesystem::path writeSpec(const TempDir& dir, const json& spec, const std::string& file = "spec.json") {
  std::ofstream(dir / file) << spec.dump();
  return dir / file;
}

int run(const std::filesystem::path& spec, const std::filesystem::path& db, std::optional<Shard> shard = std::nullopt) {
  RunSweepOptions o;
  o.spec_path = spec;
  o.db_path = db;
  o.workers = 2;
  o.quiet = true;
  o.shard = shard;
  o.job = fakeResult;
  std::ostringstream out, err;
  return runSweep(o, out, err);
}

// "job_id state result_json" of every job: what an uninterrupted run is compared on.
std::vector<std::string> rows(const std::filesystem::path& db) { return rocksweep::testing::storeRows(db); }

void exec(const std::filesystem::path& db, const std::string& sql) {
  SQLite::Database d(db.string(), SQLite::OPEN_READWRITE);
  d.exec(sql);
}

}  // namespace

TEST(Shard, ParsesKOfNAndRefusesEverythingElse) {
  const auto s = Shard::parse("2/3");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 3);
  EXPECT_EQ(s.text(), "2/3");
  for (const char* bad : {"", "3", "0/3", "4/3", "1/0", "a/b", "1/3x", "-1/3", "1//3", "2/ 3"}) {
    try {
      Shard::parse(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_EQ(e.jsonPath(), "--shard") << bad;
    }
  }
}

TEST(Shard, ShardsPartitionThePlanByPointKeepingReplicatesTogether) {
  const auto plan = smallPlan(7, 3);
  std::multiset<std::string> seen;
  for (int k = 1; k <= 3; ++k) {
    const auto part = shardOf(plan, Shard{k, 3});
    EXPECT_EQ(part.spec_hash, plan.spec_hash);
    std::set<std::size_t> points;
    for (const auto& j : part.jobs) {
      seen.insert(j.job_id);
      points.insert(j.point);
      EXPECT_EQ(j.point % 3, static_cast<std::size_t>(k - 1));
    }
    EXPECT_EQ(part.jobs.size(), points.size() * 3) << "every replicate of a point is in the point's shard";
  }
  EXPECT_EQ(seen.size(), plan.jobs.size());
  for (const auto& j : plan.jobs) EXPECT_EQ(seen.count(j.job_id), 1u) << "each job in exactly one shard";
  EXPECT_THROW(shardOf(plan, Shard{9, 9}), InputError);  // 7 points cannot fill 9 shards
}

TEST(NetworkFs, KnownNetworkFileSystemsAreRecognisedAndLocalOnesAreNot) {
  EXPECT_EQ(classifyFilesystem(0x6969)->name, "nfs");
  EXPECT_TRUE(classifyFilesystem(0x6969)->network);
  EXPECT_EQ(classifyFilesystem(0x0BD00BD0)->name, "lustre");
  EXPECT_EQ(classifyFilesystem(0x47504653)->name, "gpfs");
  EXPECT_EQ(classifyFilesystem(0xFF534D42)->name, "cifs");
  EXPECT_FALSE(classifyFilesystem(0x65735546)->network);     // FUSE: a warning only
  EXPECT_FALSE(classifyFilesystem(0xEF53).has_value());      // ext4
  EXPECT_FALSE(classifyFilesystem(0x01021994).has_value());  // tmpfs
  EXPECT_FALSE(classifyFilesystem(0x58465342).has_value());  // xfs
  TempDir dir;
  EXPECT_FALSE(storeFilesystem(dir / "not" / "yet" / "there.db").has_value()) << "the test's temp dir is a local disk";
  EXPECT_EQ(checkStoreFilesystem(dir / "s.db", false, "--db"), "");
}

TEST(Merge, ThreeShardsMergeIntoTheUninterruptedRunsStore) {
  TempDir dir;
  const auto spec = writeSpec(dir, smallSpec("merge", 8, 3));
  ASSERT_EQ(run(spec, dir / "full.db"), 0);
  std::vector<std::filesystem::path> shards;
  std::size_t shard_jobs = 0;
  for (int k = 1; k <= 3; ++k) {
    shards.push_back(dir / ("s" + std::to_string(k) + ".db"));
    ASSERT_EQ(run(spec, shards.back(), Shard{k, 3}), 0);
    shard_jobs += rows(shards.back()).size();
  }
  EXPECT_EQ(shard_jobs, 24u) << "the shards hold only their own jobs";
  std::string warnings;
  const auto report = mergeStores(dir / "merged.db", shards, false, warnings);
  EXPECT_EQ(warnings, "");
  EXPECT_EQ(report.inputs, 3u);
  EXPECT_EQ(report.jobs, 24u);
  EXPECT_EQ(report.done, 24u);
  EXPECT_EQ(report.pending, 0u);
  EXPECT_EQ(report.identical_duplicates, 0u);
  EXPECT_FALSE(std::filesystem::exists(dir / "merged.db-wal")) << "the merged store is one self-contained file";
  EXPECT_EQ(rows(dir / "merged.db"), rows(dir / "full.db"));
  // Merging again (OUT is an input too) and a shard given twice: identical duplicates, same store.
  shards.push_back(shards.front());
  const auto again = mergeStores(dir / "merged.db", shards, false, warnings);
  EXPECT_EQ(again.identical_duplicates, 24u + 9u);  // all of OUT's, and shard 1 (points 0, 3, 6) again
  EXPECT_EQ(rows(dir / "merged.db"), rows(dir / "full.db"));
}

TEST(Merge, MissingShardLeavesItsJobsPendingAndRunFinishesThem) {
  TempDir dir;
  const auto spec = writeSpec(dir, smallSpec("partial", 6, 2));
  ASSERT_EQ(run(spec, dir / "full.db"), 0);
  ASSERT_EQ(run(spec, dir / "s1.db", Shard{1, 3}), 0);
  ASSERT_EQ(run(spec, dir / "s3.db", Shard{3, 3}), 0);
  std::string warnings;
  const auto report = mergeStores(dir / "merged.db", {dir / "s1.db", dir / "s3.db"}, false, warnings);
  EXPECT_EQ(report.jobs, 12u);
  EXPECT_EQ(report.done, 8u);
  EXPECT_EQ(report.pending, 4u);
  EXPECT_NE(formatMerge(report).find("4 jobs are not finished"), std::string::npos) << formatMerge(report);
  ASSERT_EQ(run(spec, dir / "merged.db"), 0);
  EXPECT_EQ(rows(dir / "merged.db"), rows(dir / "full.db"));
}

TEST(Merge, RefusesOtherSpecsOtherModelsAndDifferingDuplicatesAndWritesNothing) {
  TempDir dir;
  const auto spec = writeSpec(dir, smallSpec("refuse", 4, 2));
  const auto other = writeSpec(dir, smallSpec("refuse", 5, 2), "other.json");
  ASSERT_EQ(run(spec, dir / "s1.db", Shard{1, 2}), 0);
  ASSERT_EQ(run(spec, dir / "s2.db", Shard{2, 2}), 0);
  ASSERT_EQ(run(other, dir / "o1.db", Shard{1, 2}), 0);
  std::string warnings;
  auto refused = [&](const std::vector<std::filesystem::path>& in, const std::string& path, const std::string& text) {
    try {
      mergeStores(dir / "out.db", in, false, warnings);
      ADD_FAILURE() << "merge accepted " << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.jsonPath(), path);
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "out.db")) << "a refused merge writes nothing";
  };
  refused({dir / "s1.db", dir / "o1.db"}, (dir / "o1.db").string(), "merge only shards of one spec");
  refused({dir / "s1.db", dir / "nope.db"}, (dir / "nope.db").string(), "no store");

  std::filesystem::copy_file(dir / "s2.db", dir / "old.db");
  exec(dir / "old.db", "UPDATE jobs SET model_version='0.0.1'");
  refused({dir / "s1.db", dir / "old.db"}, (dir / "old.db").string(), "was made by engine model 0.0.1");

  // The same job with a different (well-hashed) result in a second copy of shard 1.
  std::filesystem::copy_file(dir / "s1.db", dir / "bad.db");
  exec(dir / "bad.db",
       "UPDATE results SET result_json='{\"status\":\"ok\",\"n_fragments\":-1}', "
       "result_sha256='" +
           rocksweep::common::sha256Hex("{\"status\":\"ok\",\"n_fragments\":-1}") +
           "' "
           "WHERE job_id=(SELECT min(job_id) FROM results)");
  refused({dir / "s1.db", dir / "s2.db", dir / "bad.db"}, "SHARD", "different results in");
  // A done result that no longer matches its hash is refused too (not silently taken).
  exec(dir / "bad.db", "UPDATE results SET result_sha256='00' WHERE job_id=(SELECT min(job_id) FROM results)");
  refused({dir / "bad.db"}, (dir / "bad.db").string(), "does not match its hash");

  // A store with two sweeps is not a shard.
  ASSERT_EQ(run(other, dir / "s2.db"), 0);
  refused({dir / "s1.db", dir / "s2.db"}, (dir / "s2.db").string(), "holds 2 sweeps");
}
