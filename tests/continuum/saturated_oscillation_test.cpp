// The oscillating example at saturation, seen as the DEM would see it: the model's c_small with run
// C's counting noise added, analysed by `drumseg spectrum`'s own test (fields::analyse_oscillation)
// over the frames where the bands have reached 90 % of their final amplitude. The friction-driven
// angle flux makes the saturated bands oscillate at equal volumes; without it (angle_flux = 0), and
// in the stationary example, nothing is flagged.
#include "continuum/solve.hpp"
#include "fields/counting_noise.hpp"
#include "fields/h5.hpp"
#include "fields/limit_cycle.hpp"
#include "fields/oscillation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace drumseg::continuum::test {

namespace {

constexpr double kPi = std::numbers::pi;

fields::SpaceTimeField model_field(const std::string& file_name, const std::vector<std::string>& overrides) {
  return solve_small_fraction(
      read_model_file(std::string(DRUMSEG_SOURCE_DIR) + "/examples/continuum/" + file_name, overrides));
}

struct Verdict {
  double from = 0;
  fields::Oscillation oscillation;
};

// Run C's counting noise: seed 1's slice volumes (examples/reproduce/results/paper/run_c_s1.h5, the
// DEM's own counts, R_L = 2 R_S), AR(1) with lag-1 correlation 0.9 per 0.1 rotation (a correlation
// time of about one rotation, the analysis's power model of a DEM field; docs/analysis.md, Power).
// A grid of another size than run C's 83 slices gets their mean volume in every cell.
fields::CountingNoise run_c_noise(std::uint64_t seed) {
  const auto run = fields::h5::File::open(std::string(DRUMSEG_SOURCE_DIR) + "/examples/reproduce/results/paper/run_c_s1.h5",
                                          fields::h5::File::Mode::read_only);
  fields::CountingNoise noise;
  noise.volume_ratio = 8;
  noise.volumes = fields::slice_volumes(run, noise.volume_ratio);
  noise.seed = seed;
  return noise;
}

// The spectrum test on the noisy field over its saturated frames: those where the band amplitude
// (fields/limit_cycle.hpp, pooled over `span` rotations) is at least 90 % of its final value.
Verdict spectrum_at_saturation(const fields::SpaceTimeField& clean, double span, std::uint64_t seed) {
  Verdict v;
  v.from = fields::saturation_start(clean, span);
  fields::OscillationOptions o;
  o.from = v.from;
  v.oscillation = fields::analyse_oscillation(fields::with_counting_noise(clean, run_c_noise(seed)), o);
  return v;
}

// Longer than the oscillating example's period (12 rotations), so that its breathing is averaged out.
constexpr double kAmplitudeSpan = 20;

TEST(SaturatedOscillation, FrictionDrivenAngleFluxOscillatesAtSaturationInRunCNoise) {
  const fields::SpaceTimeField clean = model_field("aranson_tsimring_oscillating.toml", {});
  const Verdict v = spectrum_at_saturation(clean, kAmplitudeSpan, 11);
  const fields::SpaceTimeField saturated = fields::frames_between(clean, v.from, INFINITY);
  const double period = fields::autocorrelation_period(saturated);
  const double amplitude = fields::oscillation_amplitude(saturated, period);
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
