// The docs say which engine model they describe, and it is the engine's (issue 30). The convention:
// README.md and every docs/*.md hold exactly one line "Engine model: X.Y.Z" (at the start of the
// line), their title names no other engine model, and CHANGELOG.md's newest engine entry is this
// version. `rocksweep --version` prints engine::kModelVersion (cli/main.cpp), so a doc that passes
// here states what `--version` says. Bumping kModelVersion fails this test until every doc has been
// read again for the new model and its version line changed.
#include <rocksweep/engine/version.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kRoot = ROCKSWEEP_SOURCE_DIR;

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> linesOf(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The versions stated by "Engine model: X.Y.Z" lines.
std::vector<std::string> statedVersions(const std::string& text) {
  static const std::regex line(R"(^Engine model: ([0-9]+\.[0-9]+\.[0-9]+)\s*$)");
  std::vector<std::string> versions;
  for (const auto& l : linesOf(text)) {
    std::smatch m;
    if (std::regex_match(l, m, line)) versions.push_back(m[1]);
  }
  return versions;
}

// Every "engine model X.Y.Z" / "model X.Y.Z" the title (the first "# " line) names.
std::vector<std::string> titleVersions(const std::string& text) {
  static const std::regex named(R"(model ([0-9]+\.[0-9]+\.[0-9]+))", std::regex::icase);
  for (const auto& l : linesOf(text)) {
    if (l.rfind("# ", 0) != 0) continue;
    std::vector<std::string> versions;
    for (std::sregex_iterator it(l.begin(), l.end(), named), end; it != end; ++it) versions.push_back((*it)[1]);
    return versions;
  }
  return {};
}

// README.md and the docs directly under docs/ (the study reports in docs/numerics/ and
// docs/validation/ are outputs of one engine version each and name it themselves).
std::vector<fs::path> docsThatStateTheModel() {
  std::vector<fs::path> docs{kRoot / "README.md"};
  std::vector<fs::path> under_docs;
  for (const auto& entry : fs::directory_iterator(kRoot / "docs"))
    if (entry.is_regular_file() && entry.path().extension() == ".md") under_docs.push_back(entry.path());
  std::sort(under_docs.begin(), under_docs.end());
  docs.insert(docs.end(), under_docs.begin(), under_docs.end());
  return docs;
}

TEST(DocVersion, TheConventionIsReadAsWritten) {
  EXPECT_EQ(statedVersions("# T\n\nEngine model: 1.2.3\n\ntext\n"), std::vector<std::string>{"1.2.3"});
  EXPECT_EQ(statedVersions("Engine model: 1.2.3\r\n"), std::vector<std::string>{"1.2.3"});
  EXPECT_TRUE(statedVersions("measured on engine model 1.2.3\n  Engine model: 1.2.3\n").empty());
  EXPECT_EQ(statedVersions("Engine model: 1.2.3\nEngine model: 1.2.4\n").size(), 2u);
  EXPECT_EQ(titleVersions("# The model (engine model 0.7.1)\n## 1. (model 0.1.0)\n"), std::vector<std::string>{"0.7.1"});
  EXPECT_TRUE(titleVersions("# The model\n").empty());
}

TEST(DocVersion, EveryDocStatesTheEngineModelOnceAndItIsTheEngines) {
  const std::string engine = rocksweep::engine::kModelVersion;
  const auto docs = docsThatStateTheModel();
  ASSERT_GE(docs.size(), 2u) << "no docs found under " << (kRoot / "docs");
  for (const auto& doc : docs) {
    const auto versions = statedVersions(readText(doc));
    ASSERT_EQ(versions.size(), 1u) << doc << ": needs exactly one line 'Engine model: X.Y.Z' (found " << versions.size() << ")";
    EXPECT_EQ(versions.front(), engine) << doc << " states engine model " << versions.front() << ", but the engine is " << engine
                                        << " (rocksweep --version): read the doc again for " << engine
                                        << " and change its 'Engine model:' line";
  }
}

TEST(DocVersion, NoTitleNamesAnotherEngineModel) {
  const std::string engine = rocksweep::engine::kModelVersion;
  for (const auto& doc : docsThatStateTheModel())
    for (const auto& v : titleVersions(readText(doc)))
      EXPECT_EQ(v, engine) << doc << ": its title names model " << v << ", the engine is " << engine;
}

TEST(DocVersion, TheChangelogsNewestEngineEntryIsThisVersion) {
  const std::string engine = rocksweep::engine::kModelVersion;
  const fs::path changelog = kRoot / "CHANGELOG.md";
  ASSERT_TRUE(fs::exists(changelog)) << changelog;
  static const std::regex entry(R"(^## .*Engine models? )");
  for (const auto& l : linesOf(readText(changelog))) {
    if (!std::regex_search(l, entry)) continue;
    const std::regex current("(^|[^0-9.])" + std::regex_replace(engine, std::regex(R"(\.)"), R"(\.)") + "($|[^0-9.])");
    EXPECT_TRUE(std::regex_search(l, current)) << "CHANGELOG.md's newest engine entry is '" << l << "', but the engine is "
                                               << engine << ": add an entry for " << engine << " on top";
    return;
  }
  ADD_FAILURE() << "CHANGELOG.md has no '## ... Engine model X.Y.Z' entry";
}

}  // namespace
