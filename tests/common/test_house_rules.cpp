// The house rules of CONTRIBUTING.md that a cheap scan of the tree can check: every input default
// lives in schemas/ only, cli/ holds no study code, no shim headers re-export common names, test
// helpers live in tests/support under one namespace, and clang-format checks every file.
// Pattern checks, not a parser: each rule names the file and line it objects to.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kRoot = ROCKSWEEP_SOURCE_DIR;

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The C++ sources under `dir` (relative to the root), sorted.
std::vector<fs::path> sources(const std::string& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(kRoot / dir)) {
    const auto ext = e.path().extension();
    if (e.is_regular_file() && (ext == ".cpp" || ext == ".hpp")) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<fs::path> librarySources() {
  std::vector<fs::path> all;
  for (const char* d : {"common", "engine", "sweep", "results", "studies", "cli"}) {
    const auto s = sources(d);
    all.insert(all.end(), s.begin(), s.end());
  }
  return all;
}

// Every line of `file` matching `re`, as "path:line: text".
std::vector<std::string> matches(const fs::path& file, const std::regex& re) {
  std::vector<std::string> hits;
  std::ifstream in(file);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (std::regex_search(line, re)) hits.push_back(fs::relative(file, kRoot).string() + ":" + std::to_string(n) + ": " + line);
  }
  return hits;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += "\n  " + l;
  return s;
}

// Every `default` stated in schemas/*.schema.json, by property name (a name may carry different
// defaults in different places).
std::multimap<std::string, json> schemaDefaults() {
  std::multimap<std::string, json> out;
  const std::function<void(const json&)> walk = [&](const json& node) {
    if (!node.is_structured()) return;
    if (node.is_object() && node.contains("properties") && node["properties"].is_object())
      for (const auto& [name, prop] : node["properties"].items())
        if (prop.is_object() && prop.contains("default")) out.emplace(name, prop["default"]);
    for (const auto& child : node) walk(child);
  };
  for (const auto& e : fs::directory_iterator(kRoot / "schemas"))
    if (e.path().string().ends_with(".schema.json")) walk(json::parse(readText(e.path())));
  return out;
}

// A C++ literal as the JSON value it spells (0.5, 1.0, 20, std::int64_t{1}, true, "x",
// std::string("x")); null when it is not one.
json literalValue(std::string text) {
  static const std::regex wrapped(R"(^(?:std::)?\w+(?:\{|\()(.*)(?:\}|\))$)");
  std::smatch m;
  if (text.front() != '"' && std::regex_match(text, m, wrapped)) text = m[1];
  if (text == "true") return true;
  if (text == "false") return false;
  if (text.size() >= 2 && text.front() == '"' && text.back() == '"') return text.substr(1, text.size() - 2);
  static const std::regex number(R"(^-?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE]-?[0-9]+)?[uUlLfF]*$)");
  if (!std::regex_match(text, number)) return nullptr;
  return std::stod(text);
}

bool sameValue(const json& literal, const json& schema_default) {
  if (literal.is_number() && schema_default.is_number()) return literal.get<double>() == schema_default.get<double>();
  return literal == schema_default;
}

}  // namespace

TEST(HouseRules, NoInputDefaultIsRepeatedOutsideTheSchemas) {
  // `obj.value("key", literal)` or a member `key = literal;` where the schemas give `key` that
  // default. A member set to zero or false is a zero-initialised field, not a default, and is
  // let through; a value() fallback is checked whatever it is. A line that shares a schema key's
  // name and value without being that input says "not an input default" (and why).
  const auto defaults = schemaDefaults();
  ASSERT_GT(defaults.size(), 30u);  // the scan found the schemas
  const std::regex fallback(R"re(\.value\("(\w+)",\s*((?:std::)?\w*[{(]?"[^"]*"[})]?|[^,()]+?[})]?)\))re");
  // A declaration with an initialiser: `[const] TYPE name = literal;` (a struct member or a local).
  const std::regex member(R"(^\s*(?:const\s+)?[A-Za-z_][\w:<>]*\s+(\w+)\s*=\s*([-0-9.eE]+[uUlLfF]*|true)\s*;)");
  std::vector<std::string> hits;
  for (const auto& file : librarySources()) {
    std::ifstream in(file);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      if (line.find("not an input default") != std::string::npos) continue;
      const auto check = [&](const std::regex& re, bool zero_ok) {
        for (auto it = std::sregex_iterator(line.begin(), line.end(), re); it != std::sregex_iterator(); ++it) {
          const json value = literalValue((*it)[2].str());
          if (value.is_null() || (zero_ok && (value == json(false) || (value.is_number() && value.get<double>() == 0.0))))
            continue;
          const auto [lo, hi] = defaults.equal_range((*it)[1].str());
          for (auto d = lo; d != hi; ++d)
            if (sameValue(value, d->second)) {
              hits.push_back(fs::relative(file, kRoot).string() + ":" + std::to_string(n) + ": " + line);
              return;
            }
        }
      };
      check(fallback, false);
      check(member, true);
    }
  }
  EXPECT_TRUE(hits.empty()) << "defaults repeated outside schemas/ (read them with common::schemaDefault):" << joined(hits);
}

TEST(HouseRules, CliHoldsNoStudyCode) {
  // cli/ parses options and prints: no maths, no parallel runs, no gnuplot, no breakage physics.
  const std::regex study(
      R"(#include <cmath>|std::(sqrt|pow|exp|log)\(|forEachIndex\(|std::system\(|set terminal|engine/breakage/|engine::hertz)");
  std::vector<std::string> hits;
  for (const auto& file : sources("cli")) {
    const auto h = matches(file, study);
    hits.insert(hits.end(), h.begin(), h.end());
  }
  EXPECT_TRUE(hits.empty()) << "study code in cli/ (it belongs in studies/):" << joined(hits);
}

TEST(HouseRules, NoShimHeaderReExportsCommonNames) {
  // A header that only says `using common::X;` in another namespace keeps old spellings alive:
  // callers include the common header and name common::X.
  const std::regex shim(R"(^\s*using (rocksweep::)?common::\w+;)");
  std::vector<std::string> hits;
  for (const auto& file : librarySources()) {
    if (file.extension() != ".hpp") continue;
    const auto h = matches(file, shim);
    hits.insert(hits.end(), h.begin(), h.end());
  }
  EXPECT_TRUE(hits.empty()) << "shim declarations:" << joined(hits);
  EXPECT_FALSE(fs::exists(kRoot / "engine/include/rocksweep/engine/input_error.hpp"));
  EXPECT_FALSE(fs::exists(kRoot / "engine/include/rocksweep/engine/json_validation.hpp"));
}

TEST(HouseRules, TestHelpersLiveInTestsSupportUnderOneNamespace) {
  // Helper headers only in tests/support/, whose code is all in rocksweep::testing; no other
  // test or testing namespace anywhere under tests/.
  std::vector<std::string> headers, namespaces;
  const std::regex other_namespace(R"(^namespace ([\w:]+) \{)");
  const std::regex helper_namespace(R"((^|::)test(ing)?$)");
  for (const auto& file : sources("tests")) {
    const std::string rel = fs::relative(file, kRoot).string();
    if (file.extension() == ".hpp" && !rel.starts_with("tests/support/")) headers.push_back(rel);
    std::ifstream in(file);
    std::string line;
    std::smatch m;
    for (int n = 1; std::getline(in, line); ++n) {
      if (!std::regex_search(line, m, other_namespace) || m[1] == "rocksweep::testing") continue;
      const std::string name = m[1];
      if (rel.starts_with("tests/support/") || std::regex_search(name, helper_namespace))
        namespaces.push_back(rel + ":" + std::to_string(n) + ": " + line);
    }
  }
  EXPECT_TRUE(headers.empty()) << "test helpers outside tests/support/:" << joined(headers);
  EXPECT_TRUE(namespaces.empty()) << "test code in a namespace other than rocksweep::testing:" << joined(namespaces);
}

TEST(HouseRules, FormatCheckSkipsNoFile) {
  // scripts/check-format.sh formats every tracked and new C++ file: no skip list filtering
  // git's file list (it had `exclude='...'` and `grep -v -E "$exclude"`).
  const std::string script = readText(kRoot / "scripts/check-format.sh");
  ASSERT_NE(script.find("git ls-files '*.cpp' '*.hpp'"), std::string::npos);
  EXPECT_EQ(script.find("grep -v"), std::string::npos);
  EXPECT_FALSE(std::regex_search(script, std::regex(R"(^\s*exclude=)", std::regex::multiline)));
}
