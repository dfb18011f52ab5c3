#include "core/optim/robust_scale.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace calib {
namespace {

TEST(Median, OddCountIsTheMiddleElement) {
  EXPECT_EQ(Median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(Median({5.0}), 5.0);
  EXPECT_EQ(Median({-1.0, 7.0, 7.0, 0.5, 2.0}), 2.0);
}

TEST(Median, EvenCountTakesTheUpperMiddleElement) {
  EXPECT_EQ(Median({4.0, 1.0, 3.0, 2.0}), 3.0);
  EXPECT_EQ(Median({2.0, 1.0}), 2.0);
  // One of the values bit for bit, never a mean of two.
  EXPECT_EQ(Median({0.1, 0.3}), 0.3);
}

TEST(Median, EmptyIsZero) { EXPECT_EQ(Median({}), 0.0); }

TEST(MedianAveraged, OddCountIsTheMiddleElement) {
  EXPECT_EQ(MedianAveraged({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(MedianAveraged({5.0}), 5.0);
}

TEST(MedianAveraged, EvenCountAveragesTheTwoMiddleElements) {
  EXPECT_EQ(MedianAveraged({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_EQ(MedianAveraged({2.0, 1.0}), 1.5);
  EXPECT_EQ(MedianAveraged({10.0, -4.0, 6.0, 0.0, 8.0, 1.0}),
            0.5 * (1.0 + 6.0));
}

TEST(MedianAveraged, EmptyIsNaN) {
  EXPECT_TRUE(std::isnan(MedianAveraged({})));
}

TEST(Rms, ExactOnSmallInputs) {
  EXPECT_EQ(Rms({3.0, 4.0}), std::sqrt(12.5));
  EXPECT_EQ(Rms({-2.0}), 2.0);
  EXPECT_EQ(Rms({1.0, -1.0, 1.0, -1.0}), 1.0);
}

TEST(Rms, SumsInOrderAndDividesOnce) {
  // The result is sqrt((0.1^2 + 0.2^2 + 0.3^2) / 3) with the sum formed left
  // to right, the value every former copy of Rms computed.
  double sum = 0.0;
  sum += 0.1 * 0.1;
  sum += 0.2 * 0.2;
  sum += 0.3 * 0.3;
  EXPECT_EQ(Rms({0.1, 0.2, 0.3}), std::sqrt(sum / 3.0));
}

TEST(Rms, EmptyIsZero) { EXPECT_EQ(Rms({}), 0.0); }

TEST(RobustSigma, DividesTheUpperMedianByTheDistributionsMedian) {
  EXPECT_EQ(RobustSigma1d({0.0, 1.0, 2.0, 3.0}), 2.0 / kNormalMedian);
  EXPECT_EQ(RobustSigma2d({3.0, 1.0, 2.0}), 2.0 / kRayleighMedian);
  EXPECT_EQ(RobustSigma3d({1.0, 2.0}), 2.0 / kChi3Median);
  EXPECT_EQ(RobustSigma1d({}), 0.0);
  EXPECT_EQ(RobustSigma2d({}), 0.0);
  EXPECT_EQ(RobustSigma3d({}), 0.0);
}

}  // namespace
}  // namespace calib
