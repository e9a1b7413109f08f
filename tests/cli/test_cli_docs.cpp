// What documents the CLI is generated from it: the man page (help2man), the bash completion, the
// defaults in --help; and every command that prints a result can print it as JSON.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/scenes.hpp"
#include "support/specs.hpp"
#include "support/temp_dir.hpp"

namespace {

using namespace rocksweep::testing;
using nlohmann::json;
namespace fs = std::filesystem;

const fs::path kBuild = ROCKSWEEP_CLI_BUILD_DIR;

std::vector<std::string> subcommands() {
  const auto help = runCli({"--help"});
  std::vector<std::string> out;
  std::istringstream in(help.output);
  bool on = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("Subcommands:", 0) == 0) {
      on = true;
      continue;
    }
    std::istringstream words(line);
    std::string first;
    if (on && (words >> first)) out.push_back(first);
  }
  return out;
}

TEST(CliDocs, ManPageIsGeneratedFromHelpWithEveryCommand) {
  if (runShell("command -v help2man").exit_code != 0)
    GTEST_SKIP() << "help2man is not installed (scripts/install-deps.sh installs it)";
  const std::string page = readFile(kBuild / "rocksweep.1");
  ASSERT_FALSE(page.empty()) << "the build did not write " << (kBuild / "rocksweep.1");
  EXPECT_NE(page.find(".TH ROCKSWEEP \"1\""), std::string::npos);
  const auto commands = subcommands();
  ASSERT_GE(commands.size(), 10u);
  for (const auto& c : commands) EXPECT_NE(page.find(".SS " + c + "\n"), std::string::npos) << c;
  EXPECT_NE(page.find("\\-\\-workers"), std::string::npos);  // a subcommand's options are in it
  EXPECT_EQ(runShell("man -l '" + (kBuild / "rocksweep.1").string() + "' > /dev/null 2>&1 || groff -man -Tutf8 '" +
                     (kBuild / "rocksweep.1").string() + "' > /dev/null")
                .exit_code,
            0);
}

TEST(CliDocs, BashCompletionCompletesCommandsAndOptions) {
  const fs::path script = kBuild / "rocksweep.bash";
  ASSERT_TRUE(fs::exists(script));
  auto complete = [&](const std::string& words, int cword) {
    return runProgram("bash", {"-c", "source '" + script.string() + "'; COMP_WORDS=(" + words +
                                         "); COMP_CWORD=" + std::to_string(cword) + "; _rocksweep; echo \"${COMPREPLY[*]}\""})
        .output;
  };
  EXPECT_EQ(complete("rocksweep cha", 1), "charts\n");
  EXPECT_EQ(complete("rocksweep run spec.json --wor", 3), "--workers\n");
  EXPECT_NE(complete("rocksweep export --", 2).find("--hdf5"), std::string::npos);
}

TEST(CliDocs, EveryOptionTakingAValueShowsItsDefaultOrIsRequired) {
  const std::regex option(R"(^\s+(-\w,)?--([a-z0-9-]+) ([A-Z]+)(.*)$)");
  int checked = 0;
  for (const auto& c : subcommands()) {
    std::istringstream in(runCli({c, "--help"}).output);
    for (std::string line; std::getline(in, line);) {
      std::smatch m;
      if (!std::regex_match(line, m, option)) continue;  // flags have no TYPE
      ++checked;
      const std::string rest = m[4];
      EXPECT_TRUE(rest.find("REQUIRED") != std::string::npos || rest.find('=') != std::string::npos)
          << c << " --" << m[2] << " shows no default: " << line;
    }
  }
  EXPECT_GE(checked, 30);
}

class CliJson : public ::testing::Test {
 protected:
  TempDir dir;
  fs::path spec = dir / "spec.json", db = dir / "s.db";
  void SetUp() override {
    // A cheap rockfall sweep with breakage: 2 heights x 1 replicate of a 0.2 m block.
    const json s = {{"name", "json"},
                    {"base_scene",
                     {{"materials", {{"rock", rockMaterial()}}},
                      {"block", {{"diameter_m", 0.2}}},
                      {"drop_height_m", 1},
                      {"breakage", table2Breakage({{"d_min_fraction", 0.2}})},
                      {"numerics", {{"end_time_s", 0.004}}}}},
                    {"parameters", json::array({{{"path", "drop_height_m"}, {"values", {5, 10}}}})}};
    writeFile(spec, s.dump());
  }
  json runJson(const std::vector<std::string>& args) {
    const auto r = runCli(args, {});
    EXPECT_EQ(r.exit_code, 0) << r.output;
    // stdout is the JSON document; progress lines (stderr) come first, if any.
    const auto at = r.output.find('{');
    return json::parse(r.output.substr(at == std::string::npos ? 0 : at));
  }
};

TEST_F(CliJson, EveryCommandThatPrintsAResultPrintsJson) {
  const json run = runJson({"run", spec.string(), "--db", db.string(), "--quiet", "--json"});
  EXPECT_EQ(run.at("done"), 2);
  EXPECT_EQ(run.at("exit_code"), 0);
  EXPECT_EQ(runJson({"plan", spec.string(), "--db", db.string(), "--json"}).at("jobs"), 2);
  EXPECT_EQ(runJson({"status", "--db", db.string(), "--json"}).at("counts").at("done"), 2);
  EXPECT_TRUE(runJson({"check", "--db", db.string(), "--json"}).at("ok").get<bool>());
  EXPECT_EQ(runJson({"export", "--db", db.string(), "--hdf5", (dir / "x.h5").string(), "--json"}).at("jobs"), 2);
  const json charts = runJson({"charts", "--db", db.string(), "--out", (dir / "charts").string(), "--no-render", "--json"});
  EXPECT_EQ(charts.at("points"), 2);
  EXPECT_FALSE(charts.at("files").empty());
  EXPECT_GT(runJson({"predict", "--db", db.string(), "--block-diameter-m", "0.2", "--drop-height-m", "7", "--json"})
                .at("relative_breakage")
                .get<double>(),
            0.0);
}

}  // namespace
