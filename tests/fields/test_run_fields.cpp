#include "fields/oscillation.hpp"
#include "fields/run_fields.hpp"
#include "fields/synthetic_run.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

namespace drumseg::fields {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("drumseg_test_" + name + ".h5")).string();
}

TEST(RunFields, CountsAndConcentrationLayoutsReadAlike) {
  SyntheticRun s;
  s.noise = 0;
  s.snapshot_interval = 0;
  const std::string dem = temp_path("counts"), continuum = temp_path("conc");
  write_synthetic_run(dem, s);
  s.counts = false;
  write_synthetic_run(continuum, s);
  const RunFields a = read_run_fields(h5::File::open(dem, h5::File::Mode::read_only));
  const RunFields b = read_run_fields(h5::File::open(continuum, h5::File::Mode::read_only));
  ASSERT_EQ(a.small.values.size(), b.small.values.size());
  ASSERT_TRUE(a.core && b.core);
  // Counts are 60 x concentration rounded to whole grains: within half a grain.
  for (std::size_t i = 0; i < a.small.values.size(); i += 97) EXPECT_NEAR(a.small.values[i], 60 * b.small.values[i], 0.5);
  // The core fraction from counts (volume-weighted with R_L = 2 R_S) matches the written fraction
  // to the rounding of the small count: 1 grain in >= 40 x 8 x f / (1 - f).
  for (std::size_t i = 0; i < a.core->values.size(); i += 89) EXPECT_NEAR(a.core->values[i], b.core->values[i], 0.01);
  EXPECT_DOUBLE_EQ(a.mixed_small_fraction, 0.5);
  std::filesystem::remove(dem);
  std::filesystem::remove(continuum);
}

TEST(RunFields, SyntheticOscillationIsFoundAndTheStationaryMergingIsNot) {
  SyntheticRun s;
  s.snapshot_interval = 0;
  const std::string path = temp_path("osc");
  write_synthetic_run(path, s);
  const Oscillation o = analyse_oscillation(read_run_fields(h5::File::open(path, h5::File::Mode::read_only)).small, {});
  const double bin = 1 / s.rotations;  // per rotation
  EXPECT_TRUE(o.oscillating);
  EXPECT_NEAR(std::abs(o.line.frequency), 1 / s.period_rotations, bin);
  EXPECT_LT(std::abs(std::remainder(o.phase_left_right_rad - std::numbers::pi, 2 * std::numbers::pi)), 0.3);
  // The generator moves the wall S-bands' inner edges by the same +a sin: their widths oscillate,
  // and after the merging the one L-band between them (the only L track long enough) moves whole.
  EXPECT_EQ(o.small.oscillates, "width");
  EXPECT_EQ(o.large.oscillates, "position");

  s.oscillating = false;
  write_synthetic_run(path, s);
  const Oscillation q = analyse_oscillation(read_run_fields(h5::File::open(path, h5::File::Mode::read_only)).small, {});
  EXPECT_FALSE(q.oscillating);  // the merging at rotation 15 makes slow change, not a line
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace drumseg::fields
