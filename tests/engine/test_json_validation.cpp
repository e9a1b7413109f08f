#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>

#include <gtest/gtest.h>

using rocksweep::common::InputError;
using rocksweep::common::parseJsonText;

TEST(JsonText, SyntaxErrorIsInputError) { EXPECT_THROW(parseJsonText("{\"a\": ", "test"), InputError); }

TEST(JsonText, DeepNestingRejected) {
  std::string deep(100000, '[');
  EXPECT_THROW(parseJsonText(deep, "test"), InputError);
}

TEST(JsonText, NormalDocumentParses) {
  auto j = parseJsonText("{\"a\": [1, 2, {\"b\": 3}]}", "test");
  EXPECT_EQ(j["a"][2]["b"], 3);
}
