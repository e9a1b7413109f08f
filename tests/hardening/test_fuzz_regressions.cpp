// Regression tests for what the fuzzers (fuzz/) and the hostile-store tests found. Each calls the
// library function that failed, with the input that made it fail.
#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/specs.hpp"
#include "support/store_rows.hpp"
#include "support/temp_dir.hpp"

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/sweep/store_check.hpp>

#include <gtest/gtest.h>

using namespace rocksweep;
using namespace rocksweep::testing;

TEST(FuzzRegressions, CheckReportsADeeplyNestedSceneInsteadOfOverflowingTheStack) {
  // Found by reasoning over fuzz_store: checkStore hashed scene_json recursively (canonicalize,
  // dump), so a 10^5-deep scene in a damaged store crashed `rocksweep check` (SIGSEGV).
  TempDir dir;
  const auto spec = dir / "spec.json";
  writeFile(spec, twoSphereSpec("deep", {.velocities = 1, .radii = 1, .replicates = 1, .end_time_s = 0.001}));
  const auto db = dir / "deep.db";
  ASSERT_EQ(runCli({"run", spec.string(), "--db", db.string(), "--workers", "1", "--quiet"}).exit_code, 0);
  execSql(db, "UPDATE jobs SET scene_json = '" + std::string(100000, '[') + std::string(100000, ']') + "'");
  const auto report = sweep::checkStore(db);
  EXPECT_FALSE(report["ok"].get<bool>()) << report.dump(2);
}
