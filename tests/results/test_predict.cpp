// predict: bilinear in (ln d_i, ln H) over replicate means, clear errors outside the sweep.
#include <rocksweep/common/input_error.hpp>
#include <rocksweep/results/predict.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace rocksweep::results {
namespace {

// A triangular sweep (Froude-constrained): d = 1 has H 5, 20; d = 2 has H 5, 20, 80.
// B_r = 0.1 ln(H) + 0.05 ln(d) (+ sigma 0.02), d50 = 0.3 d (H/5)^-0.5: both exact under the scheme.
std::vector<GroupSummary> groups() {
  std::vector<GroupSummary> gs;
  auto add = [&](double d, double h) {
    GroupSummary g;
    g.block_diameter_m = d;
    g.drop_height_m = h;
    g.froude = 2 * h / d;
    g.members = {0, 1, 2};
    g.relative_breakage = {0.1 * std::log(h) + 0.05 * std::log(d), 0.02, 0.0, 1.0};
    g.d50_m = {0.3 * d * std::pow(h / 5.0, -0.5), 0.01 * d, 0.0, 1.0};
    gs.push_back(g);
  };
  add(1, 5);
  add(1, 20);
  add(2, 5);
  add(2, 20);
  add(2, 80);
  return gs;
}

TEST(Predict, ExactAtSweptPoints) {
  const auto p = predict(groups(), 2.0, 80.0);
  EXPECT_NEAR(p.relative_breakage, 0.1 * std::log(80.0) + 0.05 * std::log(2.0), 1e-12);
  EXPECT_NEAR(p.d50_m, 0.3 * 2.0 * std::pow(16.0, -0.5), 1e-12);
  EXPECT_NEAR(p.relative_breakage_uncertainty, 0.02, 1e-12);
  ASSERT_EQ(p.support.size(), 1u);
  EXPECT_EQ(p.min_replicates, 3u);
  EXPECT_DOUBLE_EQ(p.froude, 80.0);
}

TEST(Predict, BilinearInLogSpaceBetweenPoints) {
  const double d = 1.4, h = 11.0;
  const auto p = predict(groups(), d, h);
  EXPECT_NEAR(p.relative_breakage, 0.1 * std::log(h) + 0.05 * std::log(d), 1e-12);
  EXPECT_NEAR(p.d50_m, 0.3 * d * std::pow(h / 5.0, -0.5), 1e-12);
  EXPECT_EQ(p.support.size(), 4u);
  double wsum = 0.0;
  for (const auto& s : p.support) wsum += s.weight;
  EXPECT_NEAR(wsum, 1.0, 1e-12);
}

TEST(Predict, OutsideTheSweepIsAnInputError) {
  const auto gs = groups();
  try {
    predict(gs, 3.0, 10.0);
    ADD_FAILURE();
  } catch (const common::InputError& e) {
    EXPECT_EQ(e.jsonPath(), "--block-diameter-m");
    EXPECT_NE(std::string(e.what()).find("[1, 2] m"), std::string::npos) << e.what();
  }
  try {
    predict(gs, 1.5, 50.0);  // d = 2 reaches 80 m, d = 1 only 20 m
    ADD_FAILURE();
  } catch (const common::InputError& e) {
    EXPECT_EQ(e.jsonPath(), "--drop-height-m");
    EXPECT_NE(std::string(e.what()).find("for block size 1 m"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(predict(gs, 2.0, 50.0));  // fine at d = 2 alone
  EXPECT_THROW(predict(gs, 1.0, 4.0), common::InputError);
  EXPECT_THROW(predict(gs, -1.0, 4.0), common::InputError);
}

}  // namespace
}  // namespace rocksweep::results
