#include "fields/oscillation.hpp"
#include "fields/run_analysis.hpp"
#include "fields/run_fields.hpp"
#include "fields/synthetic_run.hpp"

#include <gtest/gtest.h>

#include <algorithm>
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

// The middle S-band (4 slices wide at rotation 0) narrows linearly to nothing at merge_rotations.
// At 600 small grains an S-band slice (run B's counts are ~150 grains a slice; at the default 60 the
// middle band's z-score is under the detection's 5) it stands out until it is narrower than the
// detection's two slices (at 1/2 of merge_rotations) or its smoothed profile no longer rises above
// the mean (nothing, at merge_rotations), and the L-bands' merging follows.
// Bands stand out from the first frame on.
TEST(RunAnalysis, BeforeMergingTakesTheFramesFromTheFirstBandToTheFirstMerging) {
  SyntheticRun s;
  s.snapshot_interval = 0;
  s.small_per_slice = 600;
  const std::string path = temp_path("before_merging");
  write_synthetic_run(path, s);
  RunAnalysisOptions o;
  o.before_merging = true;
  o.oscillation.significance.surrogates = 19;
  const RunAnalysis a = analyse_run(h5::File::open(path, h5::File::Mode::read_only), o);
  EXPECT_EQ(a.window_rule, "from the first band to the first merging");
  EXPECT_DOUBLE_EQ(a.oscillation.from_rotations, 0);
  EXPECT_GE(a.oscillation.to_rotations, 0.5 * s.merge_rotations - s.sample_interval);
  EXPECT_LE(a.oscillation.to_rotations, s.merge_rotations);
  const auto merging = std::find_if(a.history.events.begin(), a.history.events.end(),
                                    [](const BandEvent& e) { return e.type == EventType::merging; });
  ASSERT_NE(merging, a.history.events.end());
  EXPECT_LT(a.oscillation.to_rotations, merging->rotations);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace drumseg::fields
