#include <rocksweep/common/canonical_json.hpp>

#include <gtest/gtest.h>

using nlohmann::json;
using rocksweep::common::canonicalDump;

TEST(CanonicalJson, IntegralFloatsEqualIntegers) {
  EXPECT_EQ(canonicalDump(json::parse("{\"a\": 1.0}")), canonicalDump(json::parse("{\"a\": 1}")));
  EXPECT_EQ(canonicalDump(json::parse("[1e0, 2.50, -0.0]")), "[1,2.5,0]");
  EXPECT_EQ(canonicalDump(json::parse("1e300")), "1e+300");  // beyond 2^53: stays a double
}

TEST(CanonicalJson, KeysSortedAndNested) {
  EXPECT_EQ(canonicalDump(json::parse("{\"b\": {\"y\": 2.0, \"x\": 1}, \"a\": [3.0]}")), "{\"a\":[3],\"b\":{\"x\":1,\"y\":2}}");
}

TEST(CanonicalJson, ShortestRoundTripDoubles) {
  EXPECT_EQ(canonicalDump(json::parse("0.10000000000000001")), canonicalDump(json::parse("0.1")));
  const double third = 1.0 / 3.0;
  EXPECT_EQ(json::parse(canonicalDump(json(third))).get<double>(), third);
}

TEST(CanonicalJson, UnsignedAndSignedAlike) {
  EXPECT_EQ(canonicalDump(json(std::uint64_t{7})), canonicalDump(json(std::int64_t{7})));
}
