#include <rocksweep/sweep/json_path.hpp>

#include <gtest/gtest.h>

using nlohmann::json;
using rocksweep::sweep::JsonPath;

namespace {
JsonPath path(const std::string& text) {
  std::string error;
  auto p = JsonPath::parse(text, error);
  EXPECT_TRUE(p.has_value()) << error;
  return *p;
}
}  // namespace

TEST(JsonPath, ParsesKeysAndIndices) {
  const auto p = path("$.particles[1].radius_m");
  ASSERT_EQ(p.segments().size(), 3u);
  EXPECT_EQ(std::get<std::string>(p.segments()[0]), "particles");
  EXPECT_EQ(std::get<std::size_t>(p.segments()[1]), 1u);
}

TEST(JsonPath, RejectsMalformed) {
  std::string error;
  for (const char* bad : {"", "a..b", "a.", ".a", "a[", "a[x]", "a b", "a[1]b", "a[]"}) {
    EXPECT_FALSE(JsonPath::parse(bad, error).has_value()) << bad;
    EXPECT_FALSE(error.empty());
  }
}

TEST(JsonPath, SetCreatesObjectsButNotArrayElements) {
  json doc = {{"particles", json::array({{{"radius_m", 1}}})}};
  std::string error;
  EXPECT_TRUE(path("block.diameter_m").set(doc, 2.5, error));
  EXPECT_EQ(doc["block"]["diameter_m"], 2.5);
  EXPECT_TRUE(path("particles[0].radius_m").set(doc, 3, error));
  EXPECT_EQ(doc["particles"][0]["radius_m"], 3);
  EXPECT_FALSE(path("particles[4].radius_m").set(doc, 3, error));
  EXPECT_FALSE(path("block.diameter_m.x").set(doc, 3, error));  // crosses a number
  EXPECT_EQ(path("particles[0].radius_m").find(doc)->get<int>(), 3);
  EXPECT_EQ(path("nothing.here").find(doc), nullptr);
}

TEST(JsonPath, Overlaps) {
  EXPECT_TRUE(path("block").overlaps(path("block.diameter_m")));
  EXPECT_FALSE(path("block.diameter_m").overlaps(path("block.volume_m3")));
}
