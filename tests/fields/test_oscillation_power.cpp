// The oscillation test's power at run C's noise (fields/oscillation_power.hpp): a band oscillation
// well above the minimum detectable amplitude is found, none is found where there is none.
#include "fields/oscillation_power.hpp"
#include "fields/spectrum_2d.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace drumseg::fields {
namespace {

// bench/oscillation_power (bench/results/oscillation_power.csv, 40 trials a point) puts the
// minimum detectable displacement (probability 0.9 at alpha = 0.01, 99 surrogates) of a
// 20-rotation window at 6.0 mm. At 1.5 times that, 9 mm, the bench found 40 of 40 at 8 and at
// 10 mm (power above 0.91 at 95 %, and the curve is steep there): at least 9 of 10 here. A
// detector that finds nothing, or a test whose surrogates share the line's power (a running mean
// did: its power stalled at 0.1), fails; the null (d = 0) may be flagged at most once in 10 (alpha = 0.01).
TEST(OscillationPower, FindsAnOscillationAboveTheMinimumDetectableAmplitude) {
  PowerScenario s;
  s.window = 20;
  SignificanceOptions options;
  options.surrogates = 99;
  const Detection found = detection_probability(s, 1.5 * 6.0e-3, 10, 0.01, options, 77);
  EXPECT_GE(found.detected, 9);
  const Detection null = detection_probability(s, 0, 10, 0.01, options, 99);
  EXPECT_LE(null.detected, 1);
  RecordProperty("detected_of_10_at_9mm", found.detected);
}

TEST(OscillationPower, FieldHasRunCsNoiseAndMovesTheBandEdges) {
  PowerScenario s;
  s.window = 20;
  s.rho = 0;
  // With d = 0 the field is c0 plus noise of the random-mixture variance of the slice's grains.
  // Slice 10 (z = 0.0506 m, c0 = 0.494) holds run C's mixed slice volume, 23,200 / 83 = 279.5
  // small-grain volumes (v_L = 8 v_S): 138.2 small and 17.7 large grains. Jeffreys' p = 0.884,
  // c = p / (p + 8 (1 - p)) = 0.488, vbar = 1.81 v_S: var c = c (1 - c) v_S v_L / (N vbar^2) =
  // 3.9e-3. 201 independent frames: the sample variance is within 3 standard errors (30 %).
  const SpaceTimeField f = oscillating_field(s, 0, 3);
  ASSERT_EQ(f.n_z(), 83u);
  ASSERT_EQ(f.n_t(), 201u);
  const std::size_t j = 10;
  double mean = 0, var = 0;
  for (std::size_t i = 0; i < f.n_t(); ++i) mean += f.at(i, j) / static_cast<double>(f.n_t());
  for (std::size_t i = 0; i < f.n_t(); ++i) var += (f.at(i, j) - mean) * (f.at(i, j) - mean) / (f.n_t() - 1.0);
  EXPECT_NEAR(var, 3.9e-3, 0.3 * 3.9e-3);
  // A displacement d moves the left L-band by +d: at a quarter period the field at z equals the
  // noise-free c0 at z - d plus the same noise (same seed).
  s.period = 4;
  const SpaceTimeField moved = oscillating_field(s, 0.01, 3);
  const std::size_t quarter = 10;  // t = 1 rotation = T / 4: sin = 1
  for (std::size_t k : {5u, 20u, 60u}) {
    const double z = f.z[k], d = z < s.length / 2 ? 0.01 : -0.01;
    const double expected = f.at(quarter, k) + 0.3 * (std::cos(4 * std::numbers::pi * (z - d) / s.length) - std::cos(4 * std::numbers::pi * z / s.length));
    EXPECT_NEAR(moved.at(quarter, k), expected, 1e-12);
  }
}

// The surrogates' continuum is a running median of 9 rows over the expected median of 9
// exponentials, 1/5 + 1/6 + 1/7 + 1/8 + 1/9 = 0.745635: on a monotone column it keeps the row's own
// value (over 0.7456), and a line of 3 rows (a spike and its leakage) moves it by those 3 rows' step.
TEST(OscillationPower, MedianContinuumKeepsASlopeAndIgnoresALine) {
  std::vector<double> power(32);
  for (std::size_t i = 0; i < power.size(); ++i) power[i] = static_cast<double>(i);
  const double m9 = 1.0 / 5 + 1.0 / 6 + 1.0 / 7 + 1.0 / 8 + 1.0 / 9;
  EXPECT_NEAR(median_smoothed_power(power, 32, 1, 4)[12], 12 / m9, 1e-12);
  power[11] = power[13] = 500;
  power[12] = 1000;
  // rows 8..16: 8 9 10 14 15 16 and the line's 500 1000 500: the median is 15 (a mean would be 230)
  EXPECT_NEAR(median_smoothed_power(power, 32, 1, 4)[12], 15 / m9, 1e-12);
}

}  // namespace
}  // namespace drumseg::fields
