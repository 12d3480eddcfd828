// The coarsening law is recovered from band counts made by a known law.
#include "coupling/coarsening_law.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace drumseg::coupling {
namespace {

std::vector<double> geometric(double from, double to, int n) {
  std::vector<double> t;
  for (int k = 0; k < n; ++k) t.push_back(from * std::pow(to / from, k / (n - 1.0)));
  return t;
}

TEST(CoarseningLaw, RecoversAnExactLogarithmicLaw) {
  const auto t = geometric(10, 1e4, 60);
  std::vector<double> n;
  for (double v : t) n.push_back(20 - 2 * std::log(v));
  const LawFit f = fit_coarsening_law(t, n);
  EXPECT_EQ(f.kind, LawKind::logarithmic);
  EXPECT_NEAR(f.a, 20, 1e-10);
  EXPECT_NEAR(f.b, 2, 1e-11);
  EXPECT_NEAR(f.r_squared, 1, 1e-12);
}

TEST(CoarseningLaw, RecoversAnExactPowerLaw) {
  const auto t = geometric(10, 1e4, 60);
  std::vector<double> n;
  for (double v : t) n.push_back(50 * std::pow(v, -0.3));
  const LawFit f = fit_coarsening_law(t, n);
  EXPECT_EQ(f.kind, LawKind::power);
  EXPECT_NEAR(f.a, 50, 1e-9);
  EXPECT_NEAR(f.b, 0.3, 1e-12);
  // The logarithmic law cannot follow the curvature: its residual is clearly larger.
  EXPECT_GT(fit_logarithmic(t, n).rms, 10 * f.rms + 1e-3);
}

// Band counts are integers: rounding a law adds an error uniform in [-1/2, 1/2] (variance 1/12)
// that is nearly independent from sample to sample. The slope's standard error is then
// sqrt(1/12) / (sqrt(n) sd(ln t)); with n = 200 and sd(ln t) = 2.0 (ln t uniform over 6.9) that
// is 0.010, and 5 of them bound the error of b; a gets the same bound times sqrt(1 + mean^2/var).
TEST(CoarseningLaw, RecoversALogarithmicLawFromIntegerCounts) {
  const auto t = geometric(10, 1e4, 200);
  std::vector<double> n;
  for (double v : t) n.push_back(std::round(14.3 - 1.3 * std::log(v)));
  const LawFit f = fit_coarsening_law(t, n);
  EXPECT_EQ(f.kind, LawKind::logarithmic);
  double mean = 0, var = 0;
  for (double v : t) mean += std::log(v) / 200;
  for (double v : t) var += (std::log(v) - mean) * (std::log(v) - mean) / 200;
  const double se_b = std::sqrt(1.0 / 12) / (std::sqrt(200.0) * std::sqrt(var));
  EXPECT_NEAR(f.b, 1.3, 5 * se_b);
  EXPECT_NEAR(f.a, 14.3, 5 * se_b * std::sqrt(var + mean * mean));
  EXPECT_LE(f.rms, 0.5);  // a rounding error never exceeds 1/2
}

TEST(CoarseningLaw, ConstantCountsGiveNoDecay) {
  const auto t = geometric(10, 1e4, 20);
  const std::vector<double> n(t.size(), 5.0);
  const LawFit f = fit_coarsening_law(t, n);
  EXPECT_NEAR(f.b, 0, 1e-12);
  EXPECT_NEAR(f.evaluate(1e6), 5, 1e-9);
}

TEST(CoarseningLaw, RefusesTooFewOrBadSamples) {
  EXPECT_THROW(fit_coarsening_law({1, 2}, {3, 2}), std::invalid_argument);
  EXPECT_THROW(fit_coarsening_law({0, 1, 2}, {3, 2, 1}), std::invalid_argument);
  EXPECT_THROW(fit_power({1, 2, 3}, {3, 0, 1}), std::invalid_argument);
  // Samples before `from` are left out.
  EXPECT_THROW(fit_coarsening_law({1, 2, 3, 4}, {4, 3, 2, 1}, 2.5), std::invalid_argument);
}

}  // namespace
}  // namespace drumseg::coupling
