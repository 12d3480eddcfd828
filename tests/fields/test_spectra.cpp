#include "fields/line_significance.hpp"
#include "fields/oscillation.hpp"
#include "fields/spectrum_1d.hpp"
#include "fields/spectrum_2d.hpp"
#include "fields/windowing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace drumseg::fields {
namespace {

constexpr double pi = std::numbers::pi;

// Stationary bands S L S L S on [0, l] (S at the walls and in the middle), plus white noise.
SpaceTimeField banded(std::size_t n_t, std::size_t n_z, double step, double noise, std::uint64_t seed) {
  SpaceTimeField f;
  f.length = 0.32;
  for (std::size_t j = 0; j < n_z; ++j) f.z.push_back(f.length * (static_cast<double>(j) + 0.5) / static_cast<double>(n_z));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, noise);
  for (std::size_t i = 0; i < n_t; ++i) {
    f.rotations.push_back(static_cast<double>(i) * step);
    for (double z : f.z) f.values.push_back(1 + 0.5 * std::cos(4 * pi * z / f.length) + g(rng));
  }
  return f;
}

// Adds a standing oscillation: bumps on the edges of the two wall S-bands (at l/8 and 7l/8) in
// antiphase, so the field at (l - z, t) equals the field at (z, t + T/2) and Delta_right(t) is
// Delta_left(t + T/2): their phase differs by pi at the oscillation's frequency.
void add_standing_oscillation(SpaceTimeField& f, double period, double amplitude) {
  const double w = 0.04 * f.length;
  for (std::size_t i = 0; i < f.n_t(); ++i) {
    const double s = amplitude * std::sin(2 * pi * f.rotations[i] / period);
    for (std::size_t j = 0; j < f.n_z(); ++j) {
      const double zl = (f.z[j] - f.length / 8) / w, zr = (f.z[j] - 7 * f.length / 8) / w;
      f.values[i * f.n_z() + j] += s * (std::exp(-zl * zl) - std::exp(-zr * zr));
    }
  }
}

TEST(Spectra, StandingOscillationFoundWithinOneBinAndPhasePi) {
  // 200 frames of 0.1 rotation: bins of 1/20 per rotation. A period of 2.3 rotations (0.4348 per
  // rotation) falls between bins 8 and 9, the harder case for "within one bin".
  const double step = 0.1, period = 2.3;
  SpaceTimeField f = banded(200, 32, step, 0.02, 7);
  add_standing_oscillation(f, period, 0.2);
  const Oscillation o = analyse_oscillation(f, OscillationOptions{});
  const double bin = 1 / (200 * step);
  EXPECT_TRUE(o.oscillating);
  EXPECT_LE(o.significance.p_value, 0.01);
  EXPECT_NEAR(std::abs(o.line.frequency), 1 / period, bin);
  EXPECT_NEAR(o.period_rotations, period, period * period * bin * 1.01);  // dT = T^2 df
  // Angular distance of the left/right phase from pi.
  EXPECT_LT(std::abs(std::remainder(o.phase_left_right_rad - pi, 2 * pi)), 0.3);
  EXPECT_NEAR(1 / o.period_partials_rotations, 1 / period, bin);
}

TEST(Spectra, StationaryBandsWithNoiseGiveNoLineIn95Of100Seeds) {
  // At alpha = 0.01 a calibrated test flags about 1 seed in 100; more than 5 of 100 would have
  // probability 6e-4 if the false-positive rate were 1 %.
  int flagged = 0;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    OscillationOptions opt;
    opt.significance.seed = 1000 + seed;
    const Oscillation o = analyse_oscillation(banded(128, 32, 0.1, 0.05, seed), opt);
    flagged += o.oscillating;
  }
  EXPECT_LE(flagged, 5);
  RecordProperty("false_positives_of_100", flagged);
}

TEST(Spectra, ParsevalHoldsIn2DForEvenAndOddSliceCounts) {
  for (std::size_t n_z : {32u, 31u}) {
    SpaceTimeField f = banded(50, n_z, 0.1, 0.3, 3);
    const Spectrum2D s = power_spectrum_2d(f);
    const auto g = tapered(f.values, f.n_t(), f.n_z());
    double energy = 0, power = 0;
    for (double v : g) energy += v * v;
    for (double p : s.power) power += p;
    EXPECT_NEAR(power, energy, 1e-12 * energy) << "n_z = " << n_z;
  }
}

TEST(Spectra, ParsevalHoldsIn1D) {
  for (std::size_t n : {64u, 63u}) {
    std::vector<double> x(n);
    std::mt19937_64 rng(5);
    std::normal_distribution<double> g;
    for (double& v : x) v = g(rng);
    const Spectrum1D s = spectrum_1d(x, 0.1);
    std::vector<double> y = x;
    remove_linear_trend(y);
    const auto w = hann(n);
    double energy = 0;
    for (std::size_t i = 0; i < n; ++i) energy += y[i] * w[i] * y[i] * w[i];
    double power = s.power[0];
    for (std::size_t m = 1; m < s.power.size(); ++m) power += (2 * m == n ? 1 : 2) * s.power[m];
    EXPECT_NEAR(power / static_cast<double>(n), energy, 1e-12 * energy) << "n = " << n;
  }
}

// A sinusoid of amplitude a inside the band has rms a / sqrt 2: the Hann taper's main lobe (5 bins)
// lies within the band, its side lobes hold under 0.1 % of the power. White noise of sd sigma sampled
// every 0.1 rotation (Nyquist 5 per rotation) has in a band of width 0.5 the rms sigma sqrt(0.5 / 5);
// over 4,000 samples the band holds 200 bins, each power exponential: the estimate's relative error
// is about 1 / (2 sqrt 200) = 3.5 %, so 12 % is over three of them.
TEST(Spectra, BandRmsOfASinusoidAndOfWhiteNoise) {
  const std::size_t n = 4000;
  const double step = 0.1, a = 0.1;
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = a * std::sin(2 * pi * 0.4 * static_cast<double>(i) * step + 0.3);
  EXPECT_NEAR(band_rms(spectrum_1d(x, step), 0.2, 0.7), a / std::sqrt(2.0), 0.005 * a);
  EXPECT_LT(band_rms(spectrum_1d(x, step), 1.0, 2.0), 0.01 * a);  // far from it: only leakage
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 0.2);
  for (double& v : x) v = g(rng);
  EXPECT_NEAR(band_rms(spectrum_1d(x, step), 0.2, 0.7), 0.2 * std::sqrt(0.5 / 5), 0.12 * 0.2 * std::sqrt(0.1));
}

TEST(Spectra, TravellingWaveSitsAtNegativeFrequencyAndItsWavenumber) {
  // c = cos(2 pi (3 z / l - 10 t / T)): 3 wavelengths along l, 10 periods in the record, moving
  // toward +z. FFTW's exp(-i ...) puts exp(+2 pi i (k z - f t)) at column k, row -f.
  SpaceTimeField f = banded(100, 32, 0.1, 0.0, 1);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0, 0.01);  // a noise floor: a ratio to an exact zero means nothing
  for (std::size_t i = 0; i < f.n_t(); ++i)
    for (std::size_t j = 0; j < f.n_z(); ++j)
      f.values[i * f.n_z() + j] = std::cos(2 * pi * (3 * f.z[j] / f.length - 10 * f.rotations[i] / 10.0)) + noise(rng);
  const Spectrum2D s = power_spectrum_2d(f);
  const Line l = strongest_line(s, LineOptions{});
  EXPECT_EQ(l.column, 3u);
  EXPECT_EQ(l.row, 100u - 10u);
  EXPECT_NEAR(l.frequency, -1.0, 1e-12);  // 10 periods in 10 rotations
  EXPECT_NEAR(l.wavenumber, 3 / f.length, 1e-9);
}

TEST(Spectra, UnevenFramesAreRefused) {
  SpaceTimeField f = banded(40, 8, 0.1, 0.1, 1);
  f.rotations[20] += 0.05;
  EXPECT_THROW(power_spectrum_2d(f), std::invalid_argument);
}

}  // namespace
}  // namespace drumseg::fields
