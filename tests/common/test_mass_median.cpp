// The one passing-size function (d50) of a fragment list: the piece that holds the median mass.
#include <rocksweep/common/mass_median.hpp>

#include <gtest/gtest.h>

#include <stdexcept>

namespace rocksweep::common {
namespace {

double noFines(double) {
  ADD_FAILURE() << "the fines' curve was asked although a piece carries the fraction";
  return 0.0;
}

TEST(MassMedian, KnownFragmentListGivesItsMedianPiece) {
  // The validation base scene's case in miniature: the largest piece holds 70 % of the mass, so it
  // is the median, whatever the small pieces are.
  EXPECT_DOUBLE_EQ(sizeAtPassing({{0.1, 1.0}, {0.886, 7.0}, {0.5, 2.0}}, 0.0, 0.5, noFines), 0.886);
  // 3 + 3 kg reach 5 of 10 kg at the 0.3 m piece.
  EXPECT_DOUBLE_EQ(sizeAtPassing({{1.0, 4.0}, {0.2, 3.0}, {0.3, 3.0}}, 0.0, 0.5, noFines), 0.3);
  // d10 and d90 of the same list.
  EXPECT_DOUBLE_EQ(sizeAtPassing({{1.0, 4.0}, {0.2, 3.0}, {0.3, 3.0}}, 0.0, 0.1, noFines), 0.2);
  EXPECT_DOUBLE_EQ(sizeAtPassing({{1.0, 4.0}, {0.2, 3.0}, {0.3, 3.0}}, 0.0, 0.9, noFines), 1.0);
  // Exactly half at a piece's top: that piece (F reaches 0.5 there).
  EXPECT_DOUBLE_EQ(sizeAtPassing({{0.4, 0.1}, {0.2, 0.1}, {0.6, 0.2}}, 0.0, 0.5, noFines), 0.4);
}

TEST(MassMedian, AnUnbrokenBlockIsItsOwnMedian) {
  EXPECT_DOUBLE_EQ(sizeAtPassing({{1.0, 1534.0}}, 0.0, 0.5, noFines), 1.0);
  EXPECT_DOUBLE_EQ(sizeAtPassing({{0.5, 191.8}}, 0.0, 0.01, noFines), 0.5);
}

TEST(MassMedian, FinesFirstThenInsideTheirCurveWhenTheyHoldTheMedian) {
  // Fines count first: 1 kg of fines and the 0.1 m piece reach 2 of 4 kg; 0.5 kg of fines do not.
  EXPECT_DOUBLE_EQ(sizeAtPassing({{0.1, 1.0}, {0.2, 2.0}}, 1.0, 0.5, noFines), 0.1);
  EXPECT_DOUBLE_EQ(sizeAtPassing({{0.1, 1.0}, {0.2, 2.5}}, 0.5, 0.5, noFines), 0.2);
  // 6 kg of fines of 10: the median lies inside the fines, at 5/6 of their own mass.
  double asked = -1.0;
  const double d = sizeAtPassing({{1.0, 4.0}}, 6.0, 0.5, [&](double share) {
    asked = share;
    return 1e-3;
  });
  EXPECT_DOUBLE_EQ(d, 1e-3);
  EXPECT_DOUBLE_EQ(asked, 5.0 / 6.0);
}

TEST(MassMedian, RefusesAFractionOutsideItsRangeAndAnEmptyProduct) {
  EXPECT_THROW(sizeAtPassing({{1.0, 1.0}}, 0.0, 0.0, noFines), std::invalid_argument);
  EXPECT_THROW(sizeAtPassing({{1.0, 1.0}}, 0.0, 1.5, noFines), std::invalid_argument);
  EXPECT_THROW(sizeAtPassing({}, 0.0, 0.5, noFines), std::invalid_argument);
}

}  // namespace
}  // namespace rocksweep::common
