// Every schemas/examples/scene_*.json runs, and its result follows schemas/result.schema.json.
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/engine/simulate.hpp>

#include <gtest/gtest.h>

#include <filesystem>

namespace fs = std::filesystem;
using namespace rocksweep::engine;
using namespace rocksweep::common;

TEST(Examples, SceneExamplesRunAndResultsValidate) {
  std::size_t n = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(ROCKSWEEP_SOURCE_DIR) / "schemas" / "examples")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("scene_", 0) != 0 || entry.path().extension() != ".json") continue;
    ++n;
    const auto result = runScene(readJsonFile(entry.path()));
    EXPECT_EQ(result.at("status"), "ok") << name << ": " << result.value("failure", "");
    EXPECT_LT(result.at("energy").at("balance_error").get<double>(), 1e-3) << name;
    EXPECT_NO_THROW(validateAgainstSchema(result, "result")) << name;
  }
  EXPECT_GE(n, 4u);
}

TEST(Examples, ResultSchemaRejectsAMalformedResult) {
  nlohmann::json bad = {{"status", "maybe"}};
  EXPECT_ANY_THROW(validateAgainstSchema(bad, "result"));
}
