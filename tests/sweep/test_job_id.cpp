#include <rocksweep/sweep/job_id.hpp>

#include <rocksweep/common/sha256.hpp>

#include <gtest/gtest.h>

#include <set>

using nlohmann::json;
using namespace rocksweep::sweep;

TEST(JobId, Sha256KnownVectors) {
  EXPECT_EQ(rocksweep::common::sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  // Pins the id recipe: SHA-256 of canonical JSON + "\n#model_version=" + version.
  EXPECT_EQ(jobId(json::parse("{\"a\": 1.0}"), "x"), "6a0b62457ef2a38ac6454717b8c56aa5f3d85ef6b1747d07c653ef78af9a24d8");
}

TEST(JobId, CanonicalFormsShareAnId) {
  const auto a = json::parse(R"({"drop_height_m": 20.0, "block": {"diameter_m": 1}, "seed": 5})");
  const auto b = json::parse(R"({"block": {"diameter_m": 1.0}, "seed": 5, "drop_height_m": 20})");
  EXPECT_EQ(jobId(a, "0.1.0"), jobId(b, "0.1.0"));
  EXPECT_NE(jobId(a, "0.1.0"), jobId(a, "0.2.0"));  // a new model version gives new ids
  auto c = a;
  c["seed"] = 6;
  EXPECT_NE(jobId(a, "0.1.0"), jobId(c, "0.1.0"));
}

TEST(JobId, ReplicateSeedsDistinctDeterministicAndInRange) {
  const auto scene = json::parse(R"({"block": {"diameter_m": 1}, "drop_height_m": 20})");
  std::set<std::uint64_t> seeds;
  for (int r = 0; r < 1000; ++r) {
    const auto s = replicateSeed(scene, r);
    EXPECT_LT(s, std::uint64_t{1} << 53);  // scene schema: seed <= 2^53 - 1
    seeds.insert(s);
  }
  EXPECT_EQ(seeds.size(), 1000u);
  EXPECT_EQ(replicateSeed(scene, 3), replicateSeed(json::parse(R"({"drop_height_m": 20.0, "block": {"diameter_m": 1.0}})"), 3));
  EXPECT_NE(replicateSeed(scene, 0), replicateSeed(json::parse(R"({"block": {"diameter_m": 2}, "drop_height_m": 20})"), 0));
}
