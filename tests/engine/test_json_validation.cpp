#include <rocksweep/engine/input_error.hpp>
#include <rocksweep/engine/json_validation.hpp>

#include <gtest/gtest.h>

using rocksweep::engine::InputError;
using rocksweep::engine::parseJsonText;

TEST(JsonText, SyntaxErrorIsInputError) {
  EXPECT_THROW(parseJsonText("{\"a\": ", "test"), InputError);
}

TEST(JsonText, DeepNestingRejected) {
  std::string deep(100000, '[');
  EXPECT_THROW(parseJsonText(deep, "test"), InputError);
}

TEST(JsonText, NormalDocumentParses) {
  auto j = parseJsonText("{\"a\": [1, 2, {\"b\": 3}]}", "test");
  EXPECT_EQ(j["a"][2]["b"], 3);
}
