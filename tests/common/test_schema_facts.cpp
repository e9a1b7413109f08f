// The schemas are the one home of input defaults; scene facts are defined once.
#include <rocksweep/common/embedded_schemas.hpp>
#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/common/scene_facts.hpp>

#include <gtest/gtest.h>

#include "support/scenes.hpp"

#include <cmath>
#include <numbers>

using namespace rocksweep::common;
using nlohmann::json;

TEST(SchemaFacts, DefaultsComeFromTheSchemas) {
  const json scene = json::parse(schemaText("scene"));
  EXPECT_EQ(defaultGravity_m_s2(), scene["properties"]["gravity_m_s2"]["default"].get<double>());
  EXPECT_EQ(schemaDefault("scene", "/definitions/breakage/properties/d_min_m"),
            scene["definitions"]["breakage"]["properties"]["d_min_m"]["default"]);
  EXPECT_THROW(schemaDefault("scene", "/properties/block"), std::logic_error);  // no default there
}

TEST(SchemaFacts, EquivalentDiameterAndBlockSize) {
  EXPECT_NEAR(equivalentDiameter_m(std::numbers::pi / 6.0), 1.0, 1e-15);
  EXPECT_NEAR(sphereVolume_m3(equivalentDiameter_m(4.2)), 4.2, 1e-12);
  EXPECT_EQ(blockDiameter_m(json{{"block", {{"diameter_m", 2.0}}}}), 2.0);
  EXPECT_NEAR(*blockDiameter_m(json{{"block", {{"volume_m3", 4.2}}}}), std::cbrt(6.0 * 4.2 / std::numbers::pi), 1e-15);
  EXPECT_FALSE(blockDiameter_m(json{{"particles", json::array()}}).has_value());
}

TEST(SchemaValidation, UnknownKeyIsReportedAtItsPathWithTheNearestKey) {
  json scene = {
      {"materials", {{"rock", rocksweep::testing::rockMaterial()}}}, {"block", {{"diameter_m", 1.0}}}, {"drop_hieght_m", 10.0}};
  try {
    validateAgainstSchema(scene, "scene");
    FAIL() << "accepted an unknown key";
  } catch (const InputError& e) {
    EXPECT_EQ(e.jsonPath(), "$.drop_hieght_m");
    EXPECT_NE(std::string(e.what()).find("unknown key 'drop_hieght_m' at $; did you mean 'drop_height_m'?"), std::string::npos)
        << e.what();
  }
}
