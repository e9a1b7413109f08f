// `rocksweep report`: one self-contained HTML file, opened in a real headless browser (Debian's
// chromium, installed by scripts/install-deps.sh): it loads, every chart renders, no console error.
#include "support/synthetic_store.hpp"

#include "support/cli_run.hpp"
#include "support/files.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <regex>

namespace rocksweep::results {
namespace {

using rocksweep::testing::readFile;
using rocksweep::testing::runCli;
using rocksweep::testing::runShell;
using rocksweep::testing::writeFile;
using testing::freshTempDir;

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

const char* kValidation = R"({"name": "t3", "seeds": 2, "goal_relative_error": 0.1, "all_within_goal": false, "cases": [
  {"case": {"name": "Case I", "block_volume_m3": 0.5, "drop_height_m": 16.5, "measured_count": 68, "max_measured_volume_m3": 0.23},
   "simulated_count_mean": 49.2, "simulated_count_std": 40, "count_error": -0.276, "largest_simulated_mean_m3": 0.4,
   "seeds_ok": 2, "seeds_failed": 0, "within_goal": false}]})";

TEST(ReportCli, OneSelfContainedFileThatRendersInHeadlessChromium) {
  const auto dir = freshTempDir("report");
  testing::buildSyntheticStore(dir / "s.db", {{0.5, 5, 2}, {0.5, 20, 2}, {1, 5, 2}, {1, 20, 2}, {1, 50, 2}});
  writeFile(dir / "validation.json", kValidation);
  const auto html = dir / "report.html";
  const auto r = runCli({"report", "--db", (dir / "s.db").string(), "--validation", (dir / "validation.json").string(), "--out",
                         html.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  EXPECT_EQ(j.at("charts"), 4);
  EXPECT_EQ(j.at("points"), 5);
  const std::string page = readFile(html);
  // Self-contained: four inline SVG charts, nothing fetched (no link, src, import or URL but the
  // SVG namespaces).
  EXPECT_EQ(count(page, "<svg"), 4u);
  EXPECT_EQ(count(page, "<link"), 0u);
  EXPECT_EQ(count(page, " src="), 0u);
  EXPECT_EQ(count(page, "@import"), 0u);
  const std::regex url(R"(https?://[^"' )]+)");
  for (auto it = std::sregex_iterator(page.begin(), page.end(), url); it != std::sregex_iterator(); ++it)
    EXPECT_EQ(it->str().rfind("http://www.w3.org/", 0), 0u) << it->str();
  // What a reviewer needs: the parameter set, model version, spec hash, counts, failures, the
  // fit tables, the validation table and the status of every point.
  for (const char* s :
       {"Parameter set", "spec hash", "synthetic", "engine model of the jobs", "diverged", "Design equation", "incidence (95 %)",
        "Block-size distributions", "Case I", "Resolution and precision of every point", "d50 resolved"})
    EXPECT_NE(page.find(s), std::string::npos) << s;
  EXPECT_EQ(count(page, "<tr>"), count(page, "</tr>"));

  if (runShell("command -v chromium").exit_code != 0)
    GTEST_SKIP() << "chromium is not installed (Debian package chromium; scripts/install-deps.sh installs it): "
                    "the report was written and checked as text, not opened in a browser";
  const auto profile = dir / "chromium-profile";
  const auto dom = runShell("timeout 120 chromium --headless --no-sandbox --disable-gpu --user-data-dir='" + profile.string() +
                            "' --enable-logging=stderr --v=0 --dump-dom 'file://" + html.string() + "' > '" +
                            (dir / "dom.html").string() + "' 2> '" + (dir / "chromium.log").string() + "'");
  const std::string log = readFile(dir / "chromium.log");
  ASSERT_EQ(dom.exit_code, 0) << log;
  const std::string loaded = readFile(dir / "dom.html");
  EXPECT_NE(loaded.find("data-charts=\"4\""), std::string::npos) << loaded.substr(0, 2000);
  EXPECT_NE(loaded.find("data-charts-rendered=\"4\""), std::string::npos) << "a chart has no drawn extent";
  EXPECT_NE(loaded.find("data-errors=\"0\""), std::string::npos);
  EXPECT_EQ(log.find(":CONSOLE"), std::string::npos) << log;  // no console message at all
  std::filesystem::remove_all(dir);
}

TEST(ReportCli, BadInputIsRefusedWithTheOption) {
  const auto dir = freshTempDir("report-bad");
  testing::buildSyntheticStore(dir / "s.db", {{0.5, 5, 1}, {1, 20, 1}});
  writeFile(dir / "v.json", R"({"cases": 3})");
  const auto bad = runCli(
      {"report", "--db", (dir / "s.db").string(), "--validation", (dir / "v.json").string(), "--out", (dir / "r.html").string()});
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--validation"), std::string::npos) << bad.output;
  const auto missing = runCli({"report", "--db", (dir / "nope.db").string(), "--out", (dir / "r.html").string()});
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("--db"), std::string::npos) << missing.output;
  const auto no_dir = runCli({"report", "--db", (dir / "s.db").string(), "--out", (dir / "no" / "r.html").string()});
  EXPECT_EQ(no_dir.exit_code, 2) << no_dir.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "r.html"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rocksweep::results
