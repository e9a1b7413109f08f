// Hostile input through the real CLI: huge and deeply nested JSON, 1e400 (inf), NaN, negative and
// zero physical values, absurd sizes (10^10-job grid, 10^8 fragments, 10^7 particles, a
// 10^12-grain bed). Each: exit 2 with the JSON path, bounded peak RSS, no crash, in seconds.
// A diverging simulation is a failed job with its reason.
#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/specs.hpp"
#include "support/store_rows.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

using namespace rocksweep::testing;

namespace {

// Runs whose peak RSS is judged: under ASan the freed-memory quarantine (256 MiB by default)
// would count as footprint, so it is shrunk (Release builds ignore ASAN_OPTIONS).
RunLimits measured() {
  RunLimits lim;
  const char* asan = std::getenv("ASAN_OPTIONS");
  lim.env = {std::string("ASAN_OPTIONS=") + (asan ? std::string(asan) + ":" : std::string()) + "quarantine_size_mb=16"};
  lim.timeout = std::chrono::seconds(60);
  return lim;
}

// Peak RSS allowed for refusing bad input: the executable's own footprint (measured once with
// `--version`: ~13 MiB Release, ~77 MiB under ASan) plus 128 MiB. A refusal must not build
// anything in proportion to the request (an expanded 10^10-job grid would need terabytes).
long refusalRssKib() {
  static const long kib = runCli({"--version"}, measured()).peak_rss_kib + 128 * 1024;
  return kib;
}

const std::string kMaterials =
    R"("materials": {"rock": {"youngs_modulus_Pa": 1e9, "poisson_ratio": 0.25, "density_kg_m3": 2600}})";

std::string freeScene(const std::string& particles, const std::string& numerics = R"({"max_steps": 10})") {
  return "{" + kMaterials + R"(, "ground": {"type": "none"}, "particles": )" + particles + R"(, "numerics": )" + numerics + "}";
}

struct Refusal {
  std::string name, text, expect_in_message;
  const char* command = "simulate";
};

void expectRefused(const TempDir& dir, const Refusal& c) {
  const auto file = dir / (c.name + ".json");
  writeFile(file, c.text);
  auto limits = measured();
  limits.cwd = dir.path();  // where a default store (out/<name>.db) would appear
  const auto r = runCli({c.command, file.string()}, limits);
  std::printf("[hostile] %-28s exit %d, peak RSS %ld KiB, %.3f s\n", c.name.c_str(), r.exit_code, r.peak_rss_kib, r.wall_s);
  EXPECT_FALSE(r.timed_out) << c.name;
  EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.output;
  EXPECT_NE(r.output.find(c.expect_in_message), std::string::npos) << c.name << ": " << r.output;
  EXPECT_LT(r.peak_rss_kib, refusalRssKib()) << c.name;
}

std::string spec(const std::string& parameters, const std::string& extra = "") {
  return R"({"name": "hostile", "base_scene": {)" + kMaterials +
         R"(, "ground": {"type": "none"}, "particles": [{"position_m": [0, 0, 0], "radius_m": 0.01}], "numerics": {"max_steps": 10}},
           "parameters": )" +
         parameters + extra + "}";
}

}  // namespace

TEST(HostileInput, ScenesAreRefusedWithTheirPathAndBoundedMemory) {
  TempDir dir;
  const std::string one = R"([{"position_m": [0, 0, 0], "radius_m": 0.01}])";
  const std::vector<Refusal> cases = {
      {"deep-nesting", std::string(1000000, '[') + std::string(1000000, ']'), "nests deeper than"},
      {"number-overflow-1e400", freeScene(R"([{"position_m": [0, 0, 0], "radius_m": 1e400}])"), "number overflow"},
      {"nan-literal", freeScene(R"([{"position_m": [0, 0, NaN], "radius_m": 0.01}])"), "not valid JSON"},
      {"infinity-literal", freeScene(R"([{"position_m": [0, 0, 0], "radius_m": Infinity}])"), "not valid JSON"},
      {"zero-radius", freeScene(R"([{"position_m": [0, 0, 0], "radius_m": 0}])"), "$.particles[0].radius_m"},
      {"negative-radius", freeScene(R"([{"position_m": [0, 0, 0], "radius_m": -1}])"), "$.particles[0].radius_m"},
      {"zero-density",
       "{" + std::string(R"("materials": {"rock": {"youngs_modulus_Pa": 1e9, "poisson_ratio": 0.25, "density_kg_m3": 0}})") +
           R"(, "ground": {"type": "none"}, "particles": )" + one + R"(, "numerics": {"max_steps": 10}})",
       "$.materials.rock.density_kg_m3"},
      {"negative-youngs-modulus",
       "{" + std::string(R"("materials": {"rock": {"youngs_modulus_Pa": -1e9, "poisson_ratio": 0.25, "density_kg_m3": 2600}})") +
           R"(, "ground": {"type": "none"}, "particles": )" + one + R"(, "numerics": {"max_steps": 10}})",
       "$.materials.rock.youngs_modulus_Pa"},
      {"zero-time-step", freeScene(one, R"({"max_steps": 10, "dt_s": 0})"), "$.numerics.dt_s"},
      {"negative-drop-height", "{" + kMaterials + R"(, "block": {"diameter_m": 1}, "drop_height_m": -5})", "$.drop_height_m"},
      {"huge-velocity", freeScene(R"([{"position_m": [0, 0, 0], "radius_m": 0.01, "velocity_m_s": [1e300, 0, 0]}])"),
       "$.particles[0].velocity_m_s[0]"},
      {"1e8-fragments-per-event", "{" + kMaterials + R"(, "block": {"diameter_m": 50}, "drop_height_m": 100,
         "breakage": {"d_ref_m": 0.005, "e_min_ref_J_kg": 100, "selection_S_kg_J": 0.002, "t10_max_pct": 47.5, "max_fragments_per_event": 100000000}})",
       "$.breakage.max_fragments_per_event"},
      {"1e12-grain-bed", "{" + kMaterials + R"(, "block": {"diameter_m": 50}, "drop_height_m": 10,
         "ground": {"bed": {"thickness_m": 100, "grain_diameter_m": 0.01}}})",
       "$.ground.bed"},
  };
  for (const auto& c : cases) expectRefused(dir, c);
}

TEST(HostileInput, FilesOverTheSizeLimitAreRefusedBeforeReading) {
  TempDir dir;
  // 10^7 particles (~370 MB of JSON) and a sparse 1 GiB file: refused by size before any byte is parsed.
  const auto big = dir / "1e7-particles.json";
  {
    std::ofstream f(big, std::ios::binary);
    f << "{" << kMaterials << R"(, "ground": {"type": "none"}, "numerics": {"max_steps": 1}, "particles": [)";
    const std::string p = R"({"position_m":[0,0,0],"radius_m":1},)";
    for (int i = 0; i < 2000000; ++i) f << p;  // 74 MB: past the 64 MiB cap already
  }
  const auto sparse = dir / "sparse.json";
  writeFile(sparse, "{");
  std::filesystem::resize_file(sparse, 1ull << 30);
  for (const auto& file : {big, sparse}) {
    const auto r = runCli({"simulate", file.string()}, measured());
    std::printf("[hostile] %-28s exit %d, peak RSS %ld KiB, %.3f s\n", file.filename().c_str(), r.exit_code, r.peak_rss_kib,
                r.wall_s);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("larger than 64 MiB"), std::string::npos) << r.output;
    EXPECT_LT(r.peak_rss_kib, refusalRssKib());
  }
}

TEST(HostileInput, SpecsWithAbsurdGridsAreRefusedInBoundedTimeAndMemory) {
  TempDir dir;
  const std::vector<Refusal> cases = {
      {"1e10-job-grid", spec(R"([{"path": "particles[0].radius_m", "range": {"start": 0.001, "stop": 0.01, "num": 100000}},
                                 {"path": "numerics.max_steps", "range": {"start": 1, "stop": 100000, "num": 100000}}])"),
       "max_jobs", "plan"},
      {"1e9-jobs-with-replicates",
       spec(R"([{"path": "particles[0].radius_m", "range": {"start": 0.001, "stop": 0.01, "num": 100000}}])",
            R"(, "replicates": 10000)"),
       "max_jobs", "plan"},
      {"max-jobs-above-cap", spec(R"([{"path": "particles[0].radius_m", "values": [0.01]}])", R"(, "max_jobs": 1000000000)"),
       "$.max_jobs", "plan"},
      {"range-to-infinity", spec(R"([{"path": "particles[0].radius_m", "range": {"start": 0.001, "stop": 1e400, "num": 3}}])"),
       "number overflow", "plan"},
      {"derived-division-by-zero",
       spec(R"([{"path": "particles[0].radius_m", "values": [0.01, 0.02]}])",
            R"x(, "derived": {"bad": "1 / (particles[0].radius_m - particles[0].radius_m)"})x"),
       "$.derived.bad", "plan"},
  };
  for (const auto& c : cases) {
    expectRefused(dir, c);
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << c.name << ": a refused spec must leave no store";
  }
}

TEST(HostileInput, DivergingSimulationIsAFailedJobWithItsReason) {
  TempDir dir;
  // dt = 100-200 us, far above the stable step of this contact at 50 m/s: the collision blows up.
  writeFile(dir / "spec.json",
            R"({"name": "diverge", "base_scene": {)" + kMaterials + R"(, "ground": {"type": "none"}, "gravity_m_s2": 0,
      "particles": [{"position_m": [0, 0, 0], "radius_m": 0.01, "velocity_m_s": [50, 0, 0]},
                    {"position_m": [0.03, 0, 0], "radius_m": 0.01, "velocity_m_s": [-50, 0, 0]}],
      "numerics": {"end_time_s": 0.01, "dt_s": 1e-4}},
    "parameters": [{"path": "numerics.dt_s", "values": [1e-4, 2e-4]}]})");
  const auto db = dir / "d.db";
  const auto r = runCli({"run", (dir / "spec.json").string(), "--db", db.string(), "--workers", "1", "--quiet"});
  EXPECT_EQ(r.exit_code, 3) << r.output;  // finished with failed jobs: exit 3, the store is fine
  EXPECT_EQ(countRows(db, "SELECT count(*) FROM jobs WHERE state='failed' AND length(failure_reason) > 10"), 2);
  const auto status = runCli({"status", "--db", db.string()});
  EXPECT_NE(status.output.find("overlap"), std::string::npos) << status.output;
  EXPECT_EQ(runCli({"check", "--db", db.string()}).exit_code, 0);
}

TEST(HostileInput, LargeLegalSceneParsesInBoundedTime) {
  // 10^5 particles (4.6 MB of JSON), one step. nlohmann's callback parser, used before for the
  // depth limit, rescanned the particle array at every closing brace: 55 s to parse this scene
  // (Release), ~35 min for 10^6. The guard below is a hang guard, not a timing assertion.
  TempDir dir;
  std::string particles = "[";
  for (int i = 0; i < 46; ++i)
    for (int j = 0; j < 46; ++j)
      for (int k = 0; k < 46; ++k)
        particles += (particles.size() > 1 ? "," : "") + std::string(R"({"position_m":[)") + std::to_string(0.03 * i) + "," +
                     std::to_string(0.03 * j) + "," + std::to_string(0.03 * k) + R"(],"radius_m":0.01})";
  particles += "]";
  writeFile(dir / "big.json", "{" + kMaterials +
                                  R"(, "ground": {"type": "none"}, "gravity_m_s2": 0, "output": {"particles": false},
    "numerics": {"max_steps": 1}, "particles": )" +
                                  particles + "}");
  RunLimits lim;
  lim.timeout = std::chrono::seconds(240);
  const auto r = runCli({"simulate", (dir / "big.json").string(), "--out", (dir / "result.json").string()}, lim);
  std::printf("[hostile] %-28s exit %d, peak RSS %ld KiB, %.3f s\n", "97336-particle scene", r.exit_code, r.peak_rss_kib,
              r.wall_s);
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 0) << r.output;
}
