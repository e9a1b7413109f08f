#include <rocksweep/sweep/expression.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <stdexcept>

using rocksweep::sweep::Expression;

namespace {
double eval(const std::string& text, std::map<std::string, double> vars = {}) {
  return Expression::parse(text).evaluate([&](const std::string& n) -> std::optional<double> {
    auto it = vars.find(n);
    if (it == vars.end()) return std::nullopt;
    return it->second;
  });
}
}  // namespace

TEST(Expression, FroudeNumber) {
  EXPECT_DOUBLE_EQ(eval("2 * drop_height_m / block.diameter_m", {{"drop_height_m", 50}, {"block.diameter_m", 4}}), 25.0);
}

TEST(Expression, PrecedenceAndAssociativity) {
  EXPECT_DOUBLE_EQ(eval("1 + 2 * 3"), 7);
  EXPECT_DOUBLE_EQ(eval("(1 + 2) * 3"), 9);
  EXPECT_DOUBLE_EQ(eval("2 ^ 3 ^ 2"), 512);  // right-associative
  EXPECT_DOUBLE_EQ(eval("-2 ^ 2"), -4);      // -(2^2), as in mathematics
  EXPECT_DOUBLE_EQ(eval("2 ^ -1"), 0.5);
  EXPECT_DOUBLE_EQ(eval("8 / 4 / 2"), 1);
  EXPECT_DOUBLE_EQ(eval("1.5e2 - 50"), 100);
}

TEST(Expression, Functions) {
  EXPECT_DOUBLE_EQ(eval("sqrt(2 * 9.81 * 20)"), std::sqrt(2 * 9.81 * 20));
  EXPECT_DOUBLE_EQ(eval("max(1, min(5, 3))"), 3);
  EXPECT_DOUBLE_EQ(eval("cbrt(6 * v / pi)", {{"v", M_PI / 6}}), 1.0);
  EXPECT_DOUBLE_EQ(eval("log10(1000) + abs(-1)"), 4);
}

TEST(Expression, Errors) {
  for (const char* bad : {"2 *", "(1 + 2", "foo(1)", "sqrt(1, 2)", "1 $ 2", ""})
    EXPECT_THROW(Expression::parse(bad), std::invalid_argument) << bad;
  EXPECT_THROW(eval("unknown + 1"), std::invalid_argument);
  EXPECT_THROW(Expression::parse(std::string(5000, '(')), std::invalid_argument);
  const auto e = Expression::parse("a * b + a");
  EXPECT_EQ(e.variables().size(), 3u);
}
