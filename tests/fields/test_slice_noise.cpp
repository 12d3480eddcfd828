#include "fields/slice_noise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace drumseg::fields {
namespace {

double volume_fraction(double ns, double nl, double vs, double vl) { return ns * vs / (ns * vs + nl * vl); }

// The exact variance of c over N_S ~ Binomial(N, p), summed over the distribution.
double binomial_variance_of_c(int n, double p, double vs, double vl) {
  double mean = 0, second = 0;
  for (int k = 0; k <= n; ++k) {
    const double log_pmf = std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) + k * std::log(p) +
                           (n - k) * std::log1p(-p);
    const double w = std::exp(log_pmf), c = volume_fraction(k, n - k, vs, vl);
    mean += w * c;
    second += w * c * c;
  }
  return second - mean * mean;
}

TEST(SliceNoise, EqualVolumesGiveTheBinomialVariance) {
  for (double p : {0.1, 0.5, 0.89})
    for (double n : {10.0, 157.0})
      EXPECT_NEAR(random_mixture_variance(p, n, 2.0, 2.0), p * (1 - p) / n, 1e-15 * p * (1 - p) / n) << p << " " << n;
}

// Run B's mixed slice (11,600 S and 1,450 L over 83 slices: 140 S + 17.5 L, volumes 1 : 8) and a
// ten times fuller one. The delta method drops terms of relative order 1 / (N p (1 - p)), ~0.07 at
// run B's counts: it must lie within that of the exact binomial variance, and 10x closer at 10x N.
TEST(SliceNoise, DeltaMethodMatchesTheExactBinomialVarianceOfTheVolumeFraction) {
  const double p = 140.0 / 157.5, vs = 1, vl = 8;
  double previous_error = 0;
  for (int n : {157, 1570}) {
    const double exact = binomial_variance_of_c(n, p, vs, vl), approx = random_mixture_variance(p, n, vs, vl);
    const double error = std::abs(approx / exact - 1), order = 1 / (n * p * (1 - p));
    std::printf("N = %d: exact %.6g, delta method %.6g, relative error %.4f (1/(Np(1-p)) = %.4f)\n", n, exact, approx,
                error, order);
    EXPECT_LT(error, order) << n;
    if (previous_error > 0) {
      EXPECT_NEAR(error / previous_error, 0.1, 0.05);
    }
    previous_error = error;
  }
}

// The same variance in terms of c and the slice's solid volume: 140 S + 17.5 L of 8x the volume.
TEST(SliceNoise, VolumeFractionVarianceIsTheRandomMixtureVarianceAtTheSameSlice) {
  const double ns = 140, nl = 17.5, vs = 1, vl = 8;
  const double c = ns * vs / (ns * vs + nl * vl), volume = ns * vs + nl * vl;
  EXPECT_NEAR(volume_fraction_variance(c, volume, vs, vl), random_mixture_variance(ns / (ns + nl), ns + nl, vs, vl), 1e-15);
  EXPECT_TRUE(std::isnan(volume_fraction_variance(0.5, 0, vs, vl)));
}

TEST(SliceNoise, SliceCountsUseJeffreysEstimate) {
  EXPECT_DOUBLE_EQ(slice_variance(140, 17, 1, 8), random_mixture_variance(140.5 / 158, 157, 1, 8));
  EXPECT_GT(slice_variance(0, 20, 1, 8), 0);  // a pure slice keeps a finite weight
  EXPECT_GT(slice_variance(160, 0, 1, 8), 0);
  EXPECT_TRUE(std::isnan(slice_variance(0, 0, 1, 8)));
}

std::vector<double> ar1_field(double rho, int cells, int frames, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0, 1);
  std::vector<double> v(static_cast<std::size_t>(cells) * frames);
  for (int i = 0; i < cells; ++i) {
    double e = gauss(rng);
    for (int f = 0; f < frames; ++f) {
      v[static_cast<std::size_t>(f) * cells + i] = 3.0 + i + e;  // a cell's own mean is removed
      e = rho * e + std::sqrt(1 - rho * rho) * gauss(rng);
    }
  }
  return v;
}

// 64 cells x 400 frames: the estimate's spread is sqrt((1 - rho^2) / 25,600) = 0.0045 and removing
// each cell's mean biases it by about -(1 + 3 rho) / 400 = -0.008; 0.03 is well outside both.
TEST(SliceNoise, FrameAutocorrelationOfAnAr1Field) {
  for (double rho : {0.0, 0.4, 0.8}) {
    EXPECT_NEAR(frame_autocorrelation(ar1_field(rho, 64, 400, 3), 64), rho, 0.03) << rho;
  }
  std::vector<double> v = ar1_field(0.5, 4, 50, 4);
  v[10] = std::nan("");  // an empty slice in one frame is skipped
  EXPECT_NEAR(frame_autocorrelation(v, 4), 0.5, 0.3);
}

// The variance of a mean of n AR(1) samples is sigma^2 / (n fraction): 4,000 series of 200 give it
// to sqrt(2 / 4000) = 2 %; the finite-n correction at rho = 0.6 is 2 rho / (n (1 - rho^2)) ~ 1 %.
TEST(SliceNoise, EffectiveSampleFractionIsTheVarianceRatioOfAMean) {
  const double rho = 0.6;
  const int n = 200, series = 4000;
  const std::vector<double> v = ar1_field(rho, series, n, 5);
  double sum2 = 0;
  for (int s = 0; s < series; ++s) {
    double mean = 0;
    for (int f = 0; f < n; ++f) mean += v[static_cast<std::size_t>(f) * series + s] - (3.0 + s);
    mean /= n;
    sum2 += mean * mean;
  }
  const double ratio = (sum2 / series) * n;  // sigma = 1
  EXPECT_NEAR(1 / ratio, effective_sample_fraction(rho), 0.08 * effective_sample_fraction(rho));
  EXPECT_NEAR(effective_sample_fraction(0.6), 0.25, 1e-15);
  EXPECT_EQ(effective_sample_fraction(-0.2), 1.0);
}

}  // namespace
}  // namespace drumseg::fields
