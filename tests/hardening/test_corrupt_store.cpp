// A damaged store: a truncated result, a done job without its result, a scene edited under its
// job id, a job id that is not its scene's hash, a deeply nested scene, overwritten or truncated
// file bytes. Each time `rocksweep check` reports it, and the next command either resumes to the
// uninterrupted run's store (the damaged job is recomputed) or refuses with a message; never a
// damaged result read as done, never a crash.
#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/specs.hpp"
#include "support/store_rows.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <fstream>

using namespace rocksweep::testing;

namespace {

class CorruptStore : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    spec_ = *dir_ / "spec.json";
    writeFile(spec_, twoSphereSpec("corrupt", {.velocities = 4, .radii = 1, .replicates = 2, .end_time_s = 0.01}));
    clean_ = *dir_ / "clean.db";
    const auto r = runCli({"run", spec_.string(), "--db", clean_.string(), "--workers", "2", "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    expected_ = storeRows(clean_);
    ASSERT_EQ(expected_.size(), 8u);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  // A copy of the clean store (closed cleanly: no WAL) to damage.
  std::filesystem::path copy(const std::string& name) {
    const auto db = *dir_ / (name + ".db");
    std::filesystem::copy_file(clean_, db, std::filesystem::copy_options::overwrite_existing);
    return db;
  }
  CliResult check(const std::filesystem::path& db) { return runCli({"check", "--db", db.string()}); }
  CliResult run(const std::filesystem::path& db) {
    return runCli({"run", spec_.string(), "--db", db.string(), "--workers", "1", "--quiet"});
  }
  CliResult charts(const std::filesystem::path& db) {
    return runCli({"charts", "--db", db.string(), "--out", (*dir_ / ("charts-" + db.stem().string())).string()});
  }
  // The damaged job is recomputed: the store ends equal to the clean one and passes check.
  void expectResumed(const std::filesystem::path& db) {
    const auto r = run(db);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(storeRows(db), expected_);
    const auto c = check(db);
    EXPECT_EQ(c.exit_code, 0) << c.output;
  }

  static TempDir* dir_;
  static std::filesystem::path spec_, clean_;
  static std::vector<std::string> expected_;
};

TempDir* CorruptStore::dir_ = nullptr;
std::filesystem::path CorruptStore::spec_, CorruptStore::clean_;
std::vector<std::string> CorruptStore::expected_;

const char* kFirstDone = "(SELECT job_id FROM jobs WHERE state='done' ORDER BY job_id LIMIT 1)";

}  // namespace

TEST_F(CorruptStore, CleanStorePassesCheck) { EXPECT_EQ(check(clean_).exit_code, 0); }

TEST_F(CorruptStore, TruncatedResultIsDetectedAndRecomputed) {
  const auto db = copy("truncated");
  execSql(db, std::string("UPDATE results SET result_json = substr(result_json, 1, 100) WHERE job_id = ") + kFirstDone);
  const auto c = check(db);
  EXPECT_EQ(c.exit_code, 1) << c.output;
  EXPECT_NE(c.output.find("result_sha256 mismatch"), std::string::npos) << c.output;
  expectResumed(db);
}

TEST_F(CorruptStore, TruncatedResultWithMatchingHashIsDetectedAndRecomputed) {
  // A writer that hashed what it wrote: the hash matches but the JSON is cut.
  const auto db = copy("truncated-hash");
  execSql(db, std::string("UPDATE results SET result_json = substr(result_json, 1, 100), result_sha256 = NULL WHERE job_id = ") +
                  kFirstDone);
  const auto c = check(db);
  EXPECT_EQ(c.exit_code, 1) << c.output;
  EXPECT_NE(c.output.find("not valid JSON"), std::string::npos) << c.output;
  expectResumed(db);
}

TEST_F(CorruptStore, DoneJobWithoutResultIsDetectedAndRecomputed) {
  const auto db = copy("no-result");
  execSql(db, std::string("DELETE FROM results WHERE job_id = ") + kFirstDone);
  const auto c = check(db);
  EXPECT_EQ(c.exit_code, 1) << c.output;
  EXPECT_NE(c.output.find("done without a result"), std::string::npos) << c.output;
  expectResumed(db);
}

TEST_F(CorruptStore, SceneEditedUnderItsIdIsDetectedAndRunRefuses) {
  const auto db = copy("edited-scene");
  execSql(db, std::string(
                  "UPDATE jobs SET scene_json = replace(scene_json, '\"radius_m\":0.01', '\"radius_m\":0.02') WHERE job_id = ") +
                  kFirstDone);
  const auto c = check(db);
  EXPECT_EQ(c.exit_code, 1) << c.output;
  EXPECT_NE(c.output.find("id is not the hash of its scene"), std::string::npos) << c.output;
  const auto before = storeRows(db);
  const auto r = run(db);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("different scene"), std::string::npos) << r.output;
  EXPECT_EQ(storeRows(db), before);  // refused before writing anything
}

TEST_F(CorruptStore, JobIdNotMatchingItsSceneIsDetectedAndTheJobRecomputed) {
  const auto db = copy("wrong-id");
  const std::string bogus(64, 'f');
  execSql(db, "PRAGMA foreign_keys=OFF; UPDATE jobs SET job_id = '" + bogus + "' WHERE job_id = " + kFirstDone + ";");
  const auto c = check(db);
  EXPECT_EQ(c.exit_code, 1) << c.output;
  EXPECT_NE(c.output.find(bogus + ": id is not the hash of its scene"), std::string::npos) << c.output;
  // The plan's job is no longer in the store under its real id: run recomputes it; the bogus row stays
  // (check keeps reporting it) and is never read as the real job.
  const auto r = run(db);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(countRows(db, "SELECT count(*) FROM jobs WHERE state='done' AND job_id != '" + bogus + "'"), 8);
  auto rows = storeRows(db);
  std::erase_if(rows, [&](const std::string& s) { return s.rfind(bogus, 0) == 0; });
  EXPECT_EQ(rows, expected_);
}

TEST_F(CorruptStore, DeeplyNestedSceneJsonIsReportedNotACrash) {
  // A hostile store: one scene_json nested 100,000 deep (recursion in hash/dump would overflow the stack).
  const auto db = copy("deep");
  execSql(db, "UPDATE jobs SET scene_json = '" + std::string(100000, '[') + std::string(100000, ']') +
                  "' WHERE job_id = " + kFirstDone);
  const auto c = check(db);
  EXPECT_EQ(c.exit_code, 1) << c.output;
  const auto s = runCli({"status", "--db", db.string()});
  EXPECT_LT(s.exit_code, 128) << s.output;
  const auto ch = charts(db);
  EXPECT_LT(ch.exit_code, 128) << ch.output;
  const auto r = run(db);
  EXPECT_LT(r.exit_code, 128) << r.output;
}

// Where the first stored result's text sits in the file, and the size of a page.
struct ResultLocation {
  std::size_t offset = 0, page_size = 0;
};
ResultLocation locateResult(const std::filesystem::path& db) {
  const std::string bytes = readFile(db);
  ResultLocation loc;
  loc.offset = bytes.find("{\"energy\"");
  loc.page_size = (static_cast<unsigned char>(bytes[16]) << 8) | static_cast<unsigned char>(bytes[17]);
  if (loc.page_size == 1) loc.page_size = 65536;
  return loc;
}
void overwrite(const std::filesystem::path& db, std::size_t offset, std::size_t n) {
  std::fstream f(db, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(offset));
  const std::string junk(n, '\xA5');
  f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
}

TEST_F(CorruptStore, OverwrittenResultBytesAreDetectedAndRecomputed) {
  // Bit rot inside a stored result (the b-tree stays valid): only the SHA-256 can tell.
  const auto db = copy("bytes");
  const auto loc = locateResult(db);
  ASSERT_NE(loc.offset, std::string::npos);
  overwrite(db, loc.offset + 20, 200);
  const auto c = check(db);
  EXPECT_EQ(c.exit_code, 1) << c.output;
  EXPECT_NE(c.output.find("result_sha256 mismatch"), std::string::npos) << c.output;
  expectResumed(db);
}

TEST_F(CorruptStore, OverwrittenPageHeaderIsDetectedAndNoCommandCrashes) {
  // Structural damage: the b-tree header of the page holding a result.
  const auto db = copy("page");
  const auto loc = locateResult(db);
  ASSERT_NE(loc.offset, std::string::npos);
  ASSERT_GT(loc.page_size, 0u);
  overwrite(db, loc.offset / loc.page_size * loc.page_size, 12);
  const auto c = check(db);
  EXPECT_EQ(c.exit_code, 1) << c.output;
  std::printf("[corrupt page header] check: %s\n", c.output.substr(0, 300).c_str());
  for (const auto& r : {run(db), runCli({"status", "--db", db.string()}), charts(db)}) {
    EXPECT_LT(r.exit_code, 128) << "crashed: " << r.output;
    std::printf("[corrupt page header] exit %d: %s\n", r.exit_code, r.output.substr(0, 160).c_str());
  }
}

TEST_F(CorruptStore, OverwrittenHeaderIsRefusedWithAMessage) {
  const auto db = copy("header");
  {
    std::fstream f(db, std::ios::in | std::ios::out | std::ios::binary);
    f.write("this is not sqlite", 18);
  }
  for (const auto& r : {check(db), run(db), runCli({"status", "--db", db.string()}), charts(db)}) {
    EXPECT_GE(r.exit_code, 1) << r.output;
    EXPECT_LT(r.exit_code, 128) << r.output;
    EXPECT_NE(r.output.find("not a database"), std::string::npos) << r.output;
  }
}

TEST_F(CorruptStore, TruncatedFileIsRefusedOrReported) {
  const auto db = copy("cut");
  std::filesystem::resize_file(db, std::filesystem::file_size(db) / 2);
  const auto c = check(db);
  EXPECT_EQ(c.exit_code, 1) << c.output;
  for (const auto& r : {run(db), runCli({"status", "--db", db.string()}), charts(db)}) EXPECT_LT(r.exit_code, 128) << r.output;
}
