// The measures of a model's oscillation (fields/limit_cycle.hpp) and the counting noise laid over
// it (fields/counting_noise.hpp), on fields whose answers are known in closed form.
#include "fields/counting_noise.hpp"
#include "fields/limit_cycle.hpp"
#include "fields/slice_noise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace drumseg::fields {
namespace {

constexpr double kPi = std::numbers::pi;

// c = 0.5 + a(t) cos(2 pi z / l) sin(2 pi t / T) on 40 slices, frames every `step` rotations.
SpaceTimeField standing_wave(double period, double rotations, double step, double growth) {
  SpaceTimeField f;
  f.length = 1;
  for (int j = 0; j < 40; ++j) f.z.push_back((j + 0.5) / 40);
  for (int i = 0; step * i <= rotations + 1e-9; ++i) {
    const double t = step * i, a = 0.2 * (growth > 0 ? 1 - std::exp(-t / growth) : 1);
    f.rotations.push_back(t);
    for (double z : f.z) f.values.push_back(0.5 + a * std::cos(2 * kPi * z) * std::sin(2 * kPi * t / period));
  }
  return f;
}

TEST(LimitCycle, PeriodAndAmplitudeOfAStandingWave) {
  // 7.3 rotations at 0.1-rotation frames: the lag grid holds it to 0.05 frames after the parabola;
  // the bound 0.5 % is a tenth of a frame. The slices' amplitudes 0.2 |cos| have the rms 0.2 / sqrt 2;
  // over whole periods the fit is exact but for the period's error (below 1e-3 relative).
  const SpaceTimeField f = standing_wave(7.3, 80, 0.1, 0);
  const double period = autocorrelation_period(f);
  EXPECT_NEAR(period, 7.3, 0.005 * 7.3);
  EXPECT_NEAR(oscillation_amplitude(f, 7.3), 0.2 / std::sqrt(2.0), 1e-3);
  EXPECT_NEAR(oscillation_amplitude(f, period), 0.2 / std::sqrt(2.0), 5e-3);
}

TEST(LimitCycle, NoPeriodWithoutOscillation) {
  SpaceTimeField f = standing_wave(7.3, 40, 0.1, 0);
  for (std::size_t i = 0; i < f.n_t(); ++i)
    for (std::size_t j = 0; j < f.n_z(); ++j) f.values[i * f.n_z() + j] = 0.5 + 0.01 * static_cast<double>(i);
  EXPECT_EQ(autocorrelation_period(f), 0);
}

TEST(LimitCycle, SaturationOfAGrowingOscillation) {
  // a(t) = 0.2 (1 - exp(-t / 5)): pooled over 3 periods (T = 2) the band amplitude is 90 % of its
  // final value near t = 5 ln 10 = 11.5 plus about half the span (the pooled mean lags by that):
  // between 11.5 and 11.5 + 6 rotations.
  const SpaceTimeField f = standing_wave(2, 100, 0.1, 5);
  const double start = saturation_start(f, 6);
  EXPECT_GT(start, 5 * std::log(10.0));
  EXPECT_LT(start, 5 * std::log(10.0) + 6);
}

TEST(CountingNoise, VarianceAndFrameCorrelationOfTheDem) {
  // A uniform c = 0.5 over 50 slices of volume 300 small grains (volume ratio 8) and 2000 frames:
  // the noise's variance is slice_noise's; the sample variance of 1e5 AR(1) values with rho 0.81
  // (0.9 per 0.1 rotation at 0.2-rotation frames) has a relative sd of about
  // sqrt(2 (1 + rho^2) / (1 - rho^2) / 1e5) = 0.0077: within 4 % is 5 sd. Lag-1 correlation within 0.02
  // (its sd ~ sqrt((1 - rho^2) / 1e5) = 0.002, plus the per-slice means' bias ~ 1 / 2000).
  SpaceTimeField c;
  c.length = 1;
  for (int j = 0; j < 50; ++j) c.z.push_back((j + 0.5) / 50);
  for (int i = 0; i < 2000; ++i) c.rotations.push_back(0.2 * i);
  c.values.assign(c.n_t() * c.n_z(), 0.5);
  CountingNoise noise;
  noise.volumes.assign(50, 300.0);
  noise.seed = 5;
  const SpaceTimeField noisy = with_counting_noise(c, noise);
  double s = 0;
  for (double v : noisy.values) s += (v - 0.5) * (v - 0.5);
  const double variance = s / static_cast<double>(noisy.values.size());
  EXPECT_NEAR(variance, volume_fraction_variance(0.5, 300, 1, 8), 0.04 * variance);
  EXPECT_NEAR(frame_autocorrelation(noisy.values, 50), 0.81, 0.02);
}

}  // namespace
}  // namespace drumseg::fields
