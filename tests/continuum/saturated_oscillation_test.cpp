// The oscillating example at saturation, seen as the DEM would see it: the model's c_small with run
// C's counting noise added, analysed by `drumseg spectrum`'s own test (fields::analyse_oscillation)
// over the frames where the bands have reached 90 % of their final amplitude. The friction-driven
// angle flux makes the saturated bands oscillate at equal volumes; without it (angle_flux = 0), and
// in the stationary example, nothing is flagged.
#include "continuum/model_file.hpp"
#include "continuum/integrate.hpp"
#include "fields/h5.hpp"
#include "fields/oscillation.hpp"
#include "fields/slice_noise.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace drumseg::continuum::test {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kVolumeRatio = 8;  // run C: R_L = 2 R_S

// The model's c_small on its output frames (the first frame is the initial state).
fields::SpaceTimeField model_field(const std::string& file_name, const std::vector<std::string>& overrides) {
  const ModelFile f =
      read_model_file(std::string(DRUMSEG_SOURCE_DIR) + "/examples/continuum/" + file_name, overrides);
  auto m = f.make_model();
  const Trajectory tr = solve(*m, initial_state(f, *m), 0.0, f.output_times(), f.solver);
  fields::SpaceTimeField c;
  c.length = f.grid.length;
  for (int i = 0; i < f.grid.cells; ++i) c.z.push_back(f.grid.centre(i));
  std::vector<double> row(f.grid.cells);
  for (std::size_t k = 0; k < tr.times.size(); ++k) {
    m->output_field(0, tr.times[k], tr.y[k].data(), row.data());
    c.rotations.push_back(tr.times[k]);
    c.values.insert(c.values.end(), row.begin(), row.end());
  }
  return c;
}

// Run C seed 1's slice solid volumes in small-grain volumes, n_S + 8 n_L, each slice's mean over
// the run (examples/reproduce/results/paper/run_c_s1.h5, the DEM's own counts).
std::vector<double> run_c_slice_volumes() {
  const auto run = fields::h5::File::open(
      std::string(DRUMSEG_SOURCE_DIR) + "/examples/reproduce/results/paper/run_c_s1.h5", fields::h5::File::Mode::read_only);
  const auto n_small = run.read<double>("/fields/n_small"), n_large = run.read<double>("/fields/n_large");
  const std::size_t slices = run.dims("/fields/n_small").at(1), frames = n_small.size() / slices;
  std::vector<double> volume(slices, 0.0);
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t j = 0; j < slices; ++j)
      volume[j] += (n_small[f * slices + j] + kVolumeRatio * n_large[f * slices + j]) / static_cast<double>(frames);
  return volume;
}

// c plus run C's counting noise: in each slice the random-mixture variance of the volume fraction at
// that slice's solid volume (fields/slice_noise.hpp, the analysis's and the fits' noise model), AR(1)
// from frame to frame with lag-1 correlation 0.9 per 0.1 rotation (a correlation time of about one
// rotation, the analysis's power model of a DEM field), independent across slices. A grid of another
// size than run C's 83 slices gets run C's mean slice volume in every cell.
fields::SpaceTimeField with_run_c_noise(const fields::SpaceTimeField& c, std::uint64_t seed) {
  const std::vector<double> slices = run_c_slice_volumes();
  double mean_volume = 0;
  for (double v : slices) mean_volume += v / static_cast<double>(slices.size());
  const std::size_t nz = c.n_z();
  const double step = c.rotations.at(1) - c.rotations.at(0);
  const double rho = std::pow(0.9, step / 0.1), innovation = std::sqrt(1 - rho * rho);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0, 1);
  std::vector<double> e(nz);
  for (double& v : e) v = normal(rng);
  fields::SpaceTimeField noisy = c;
  for (std::size_t f = 0; f < c.n_t(); ++f)
    for (std::size_t j = 0; j < nz; ++j) {
      if (f > 0) e[j] = rho * e[j] + innovation * normal(rng);
      const double x = std::clamp(c.at(f, j), 0.0, 1.0), volume = nz == slices.size() ? slices[j] : mean_volume;
      noisy.values[f * nz + j] += e[j] * std::sqrt(fields::volume_fraction_variance(x, volume, 1, kVolumeRatio));
    }
  return noisy;
}

// The band amplitude: the rms of c about its frame mean over the trailing `span` rotations (a breathing
// pattern's rms passes through its minimum twice a period; over a span longer than the period it does
// not). The saturated regime starts at the first frame from which it stays >= 90 % of its final value.
double saturation_start(const fields::SpaceTimeField& c, double span) {
  std::vector<double> square(c.n_t());
  for (std::size_t f = 0; f < c.n_t(); ++f) {
    double mean = 0, s = 0;
    for (std::size_t j = 0; j < c.n_z(); ++j) mean += c.at(f, j) / static_cast<double>(c.n_z());
    for (std::size_t j = 0; j < c.n_z(); ++j) s += (c.at(f, j) - mean) * (c.at(f, j) - mean) / static_cast<double>(c.n_z());
    square[f] = s;
  }
  std::vector<double> amplitude(c.n_t());
  for (std::size_t f = 0; f < c.n_t(); ++f) {
    double s = 0;
    int n = 0;
    for (std::size_t g = 0; g <= f; ++g)
      if (c.rotations[g] >= c.rotations[f] - span) s += square[g], ++n;
    amplitude[f] = std::sqrt(s / n);
  }
  std::size_t start = c.n_t() - 1;
  while (start > 0 && amplitude[start - 1] >= 0.9 * amplitude.back()) --start;
  return c.rotations[start];
}

// The period from the field's autocorrelation in time (detrended per slice, pooled over slices): the
// lag of its first maximum after its first minimum, refined by a parabola through three lags.
double autocorrelation_period(const fields::SpaceTimeField& c) {
  const std::size_t nt = c.n_t(), nz = c.n_z();
  std::vector<double> x(c.values);
  for (std::size_t j = 0; j < nz; ++j) {
    double mean = 0;
    for (std::size_t f = 0; f < nt; ++f) mean += x[f * nz + j] / static_cast<double>(nt);
    for (std::size_t f = 0; f < nt; ++f) x[f * nz + j] -= mean;
  }
  auto r = [&](std::size_t lag) {
    double s = 0;
    for (std::size_t f = 0; f + lag < nt; ++f)
      for (std::size_t j = 0; j < nz; ++j) s += x[f * nz + j] * x[(f + lag) * nz + j];
    return s / static_cast<double>(nt - lag);
  };
  std::size_t lag = 1;
  while (lag < nt / 2 && r(lag + 1) <= r(lag)) ++lag;
  while (lag < nt / 2 && r(lag + 1) > r(lag)) ++lag;
  if (lag >= nt / 2) return 0;
  const double a = r(lag - 1), b = r(lag), d = r(lag + 1);
  const double step = c.rotations[1] - c.rotations[0];
  return (static_cast<double>(lag) + 0.5 * (a - d) / (a - 2 * b + d)) * step;
}

// The oscillation's amplitude in c: in each slice the amplitude of the sinusoid of that period (least
// squares over a whole number of periods, so cos and sin are orthogonal), rms over the slices.
double oscillation_amplitude(const fields::SpaceTimeField& c, double period) {
  const double step = c.rotations[1] - c.rotations[0];
  const auto frames = static_cast<std::size_t>(std::floor((c.rotations.back() - c.rotations.front()) / period) * period / step);
  double sum = 0;
  for (std::size_t j = 0; j < c.n_z(); ++j) {
    double mean = 0, a = 0, b = 0;
    for (std::size_t f = 0; f < frames; ++f) mean += c.at(f, j) / static_cast<double>(frames);
    for (std::size_t f = 0; f < frames; ++f) {
      const double phase = 2 * kPi * static_cast<double>(f) * step / period;
      a += 2 * (c.at(f, j) - mean) * std::cos(phase) / static_cast<double>(frames);
      b += 2 * (c.at(f, j) - mean) * std::sin(phase) / static_cast<double>(frames);
    }
    sum += (a * a + b * b) / static_cast<double>(c.n_z());
  }
  return std::sqrt(sum);
}

struct Verdict {
  double from = 0;
  fields::Oscillation oscillation;
};

// The spectrum test on the noisy field over its saturated frames.
Verdict spectrum_at_saturation(const fields::SpaceTimeField& clean, double span, std::uint64_t seed) {
  Verdict v;
  v.from = saturation_start(clean, span);
  fields::OscillationOptions o;
  o.from = v.from;
  v.oscillation = fields::analyse_oscillation(with_run_c_noise(clean, seed), o);
  return v;
}

// Longer than the oscillating example's period (12 rotations), so that its breathing is averaged out.
constexpr double kAmplitudeSpan = 20;

TEST(SaturatedOscillation, FrictionDrivenAngleFluxOscillatesAtSaturationInRunCNoise) {
  const fields::SpaceTimeField clean = model_field("aranson_tsimring_oscillating.toml", {});
  const Verdict v = spectrum_at_saturation(clean, kAmplitudeSpan, 11);
  const fields::SpaceTimeField saturated = fields::frames_between(clean, v.from, INFINITY);
  const double period = autocorrelation_period(saturated), amplitude = oscillation_amplitude(saturated, period);
  // The analysis's minimum detectable oscillation at run C's noise (docs/analysis.md, Power): band
  // edges displaced by d = 4.6 mm in a 60-rotation window (this window is longer: the bound is
  // conservative) in bands 1/2 + 0.3 cos(4 pi z / l); that field's amplitude in c at slice z is
  // |dc0/dz| d, rms over z 0.3 (4 pi / l) d / sqrt 2.
  const double minimum_detectable = 0.3 * 4 * kPi / clean.length * 4.6e-3 / std::sqrt(2.0);
  std::cout << "saturated from rotation " << v.from << "; p = " << v.oscillation.significance.p_value
            << ", spectrum period " << v.oscillation.period_rotations << " rotations (bin), autocorrelation period "
            << period << " rotations; amplitude " << amplitude << " in c against the minimum detectable "
            << minimum_detectable << "\n";
  EXPECT_LT(v.from, 40) << "the bands should saturate early";
  EXPECT_TRUE(v.oscillation.oscillating);
  EXPECT_LT(v.oscillation.significance.p_value, 0.01);
  EXPECT_GT(amplitude, minimum_detectable);
  // The line is the oscillation itself: its bin holds the autocorrelation's period within one bin
  // (the bins are 1 / window apart in frequency).
  const double window = v.oscillation.to_rotations - v.oscillation.from_rotations;
  EXPECT_NEAR(1 / v.oscillation.period_rotations, 1 / period, 1 / window);
}

TEST(SaturatedOscillation, WithoutTheAngleFluxNothingIsFlagged) {
  const fields::SpaceTimeField clean = model_field("aranson_tsimring_oscillating.toml", {"angle_flux=0"});
  const Verdict v = spectrum_at_saturation(clean, kAmplitudeSpan, 11);
  std::cout << "saturated from rotation " << v.from << "; p = " << v.oscillation.significance.p_value << "\n";
  EXPECT_FALSE(v.oscillation.oscillating);
}

TEST(SaturatedOscillation, StationaryExampleIsNotFlagged) {
  const fields::SpaceTimeField clean = model_field("aranson_tsimring_stationary.toml", {});
  const Verdict v = spectrum_at_saturation(clean, kAmplitudeSpan, 11);
  std::cout << "saturated from rotation " << v.from << "; p = " << v.oscillation.significance.p_value << "\n";
  EXPECT_FALSE(v.oscillation.oscillating);
}

}  // namespace

}  // namespace drumseg::continuum::test
