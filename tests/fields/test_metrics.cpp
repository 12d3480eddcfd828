#include "fields/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace drumseg::fields {
namespace {

// Reference on whole slices only: indices [first, last) of c, no partial weights.
double reference_over_whole_slices(const std::vector<double>& c, std::size_t first, std::size_t last) {
  double sum = 0;
  for (std::size_t i = first; i < last; ++i) sum += c[i];
  const double mean = sum / static_cast<double>(last - first);
  double deviation = 0;
  for (std::size_t i = first; i < last; ++i) deviation += std::abs(c[i] - mean);
  return deviation / static_cast<double>(last - first) / mean;
}

std::vector<double> refine(const std::vector<double>& c, std::size_t factor) {
  std::vector<double> fine;
  for (double value : c) fine.insert(fine.end(), factor, value);
  return fine;
}

TEST(Segregation, UniformFieldIsExactlyZero) {
  const std::vector<double> c(37, 0.3);
  const Segregation s = segregation(c);
  EXPECT_EQ(s.total, 0.0);
  EXPECT_EQ(s.left, 0.0);
  EXPECT_EQ(s.right, 0.0);
  EXPECT_EQ(segregation_over(c, 0.13, 0.71), 0.0);
}

TEST(Segregation, AlternatingBandsOfEqualLengthGiveOne) {
  // Four bands of 5 slices each: 2,2,2,2,2,0,0,0,0,0,2,...; mean 1 and |c - 1| = 1 everywhere.
  std::vector<double> c;
  for (int band = 0; band < 4; ++band) c.insert(c.end(), 5, band % 2 == 0 ? 2.0 : 0.0);
  const Segregation s = segregation(c);
  EXPECT_DOUBLE_EQ(s.total, 1.0);
  EXPECT_DOUBLE_EQ(s.left, 1.0);
  EXPECT_DOUBLE_EQ(s.right, 1.0);
}

TEST(Segregation, SinusoidMatchesAnalyticTwoAOverPi) {
  // c = 1 + A sin(2 pi m z / l) sampled at slice midpoints, n = 2 m N slices, so every half
  // period holds N whole slices and the zeros of sin fall on slice boundaries. The mean is
  // then 1 and Delta = A * (1/N) sum_k sin(pi (k + 1/2) / N) = A / (N sin(pi / 2N)), the
  // midpoint rule for (1/pi) int_0^pi |sin| = 2/pi. Its error is
  // 2A/pi * ((pi/2N) / sin(pi/2N) - 1) ~ 2A/pi * pi^2 / (24 N^2); tolerance is twice that.
  const double amplitude = 0.5;
  const int periods = 5;
  const int per_half_period = 200;
  const int n = 2 * periods * per_half_period;
  std::vector<double> c(n);
  for (int i = 0; i < n; ++i)
    c[i] = 1 + amplitude * std::sin(2 * std::numbers::pi * periods * (i + 0.5) / n);

  const double analytic = 2 * amplitude / std::numbers::pi;
  const double x = std::numbers::pi / (2 * per_half_period);
  const double tolerance = 2 * analytic * x * x / 6;  // = 2 * analytic * pi^2 / (24 N^2)
  const double result = segregation_over(c, 0, 1);
  EXPECT_NEAR(result, analytic, tolerance);
  EXPECT_GT(result, analytic);  // the midpoint rule overestimates the integral of concave |sin|
  EXPECT_NEAR(result, amplitude / (per_half_period * std::sin(x)), 1e-12);
}

TEST(Segregation, HalvesAreNormalisedByTheirOwnMean) {
  // Left half uniform, right half two equal bands of 2 and 0.
  const std::vector<double> c{1, 1, 1, 1, 2, 2, 0, 0};
  const Segregation s = segregation(c);
  EXPECT_DOUBLE_EQ(s.left, 0.0);
  EXPECT_DOUBLE_EQ(s.right, 1.0);
  EXPECT_DOUBLE_EQ(s.total, 0.5);  // mean 1, |c - 1| is 0 on the left and 1 on the right

  // Left [1, 3]: mean 2, deviation 1 -> 0.5; right [4, 4]: 0; whole: mean 3,
  // deviations 2, 0, 1, 1 -> (4 / 4) / 3.
  const std::vector<double> d{1, 3, 4, 4};
  const Segregation t = segregation(d);
  EXPECT_DOUBLE_EQ(t.left, 0.5);
  EXPECT_DOUBLE_EQ(t.right, 0.0);
  EXPECT_DOUBLE_EQ(t.total, 1.0 / 3.0);
}

TEST(Segregation, OddSliceCountSplitsTheMiddleSliceByHand) {
  // c = [1, 2, 4] on three slices; l/2 cuts slice 1 in half.
  // Left (slice units [0, 1.5]): weights 1, 0.5; mean 2/1.5 = 4/3;
  //   deviation 1/3 + 0.5 * 2/3 = 2/3 -> (2/3) / 1.5 / (4/3) = 1/3.
  // Right ([1.5, 3]): weights 0.5, 1; mean 5/1.5 = 10/3;
  //   deviation 0.5 * 4/3 + 2/3 = 4/3 -> (4/3) / 1.5 / (10/3) = 4/15.
  // Whole: mean 7/3; deviation 4/3 + 1/3 + 5/3 = 10/3 -> (10/3) / 3 / (7/3) = 10/21.
  const std::vector<double> c{1, 2, 4};
  const Segregation s = segregation(c);
  EXPECT_NEAR(s.left, 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(s.right, 4.0 / 15.0, 1e-15);
  EXPECT_NEAR(s.total, 10.0 / 21.0, 1e-15);
}

TEST(Segregation, PartialSlicesAgreeWithARefinedCopy) {
  // Refining every slice into 10 equal parts leaves the field unchanged and puts the cuts
  // at a = 0.1, b = 0.8 and at l/2 on whole fine slices, where no partial weight arises.
  const std::vector<double> c{0.5, 3.0, 1.0, 0.0, 2.5, 4.0, 1.5};
  const std::size_t factor = 10;
  const std::vector<double> fine = refine(c, factor);
  const std::size_t n = fine.size();  // 70

  const Segregation s = segregation(c);
  EXPECT_NEAR(s.total, reference_over_whole_slices(fine, 0, n), 1e-13);
  EXPECT_NEAR(s.left, reference_over_whole_slices(fine, 0, n / 2), 1e-13);
  EXPECT_NEAR(s.right, reference_over_whole_slices(fine, n / 2, n), 1e-13);
  // 0.1 * 7 = 0.7 and 0.8 * 7 = 5.6 cut coarse slices 0 and 5; on the fine grid they are
  // the boundaries 7 and 56.
  EXPECT_NEAR(segregation_over(c, 0.1, 0.8), reference_over_whole_slices(fine, 7, 56), 1e-13);
}

TEST(Segregation, ZeroMeanGivesZero) {
  const std::vector<double> c(9, 0.0);
  EXPECT_EQ(segregation(c).total, 0.0);
  const std::vector<double> d{0, 0, 0, 5};
  EXPECT_EQ(segregation(d).left, 0.0);
  EXPECT_DOUBLE_EQ(segregation(d).right, 1.0);  // right half [0, 5]: mean 2.5, |dev| 2.5
}

TEST(Segregation, RejectsBadIntervalsAndEmptyFields) {
  const std::vector<double> c{1, 2};
  EXPECT_THROW(segregation_over(c, 0.5, 0.5), std::invalid_argument);
  EXPECT_THROW(segregation_over(c, -0.1, 0.5), std::invalid_argument);
  EXPECT_THROW(segregation_over(c, 0.2, 1.1), std::invalid_argument);
  EXPECT_THROW(segregation_over(std::vector<double>{}, 0, 1), std::invalid_argument);
}

}  // namespace
}  // namespace drumseg::fields
