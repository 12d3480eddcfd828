#include "fields/band_history.hpp"
#include "fields/radial_core.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace drumseg::fields {
namespace {

// 12 slices, S [0,3) L [3,6) S [6,9) L [9,12), over 11 frames (rotations 0..10). The core fraction
// of the left L-band falls 0.9 -> 0.4 by 0.05 per rotation: below the threshold 0.52 from rotation 8
// (0.5) on. The right L-band's falls 0.7 -> 0.2: below 0.52 from rotation 4 (0.5). S-band slices
// keep 1. Thresholds sit between sample values so that round-off cannot move a crossing.
struct CoreCase {
  SpaceTimeField c, core;
};

CoreCase core_case() {
  CoreCase k;
  for (SpaceTimeField* f : {&k.c, &k.core}) {
    for (int j = 0; j < 12; ++j) f->z.push_back((j + 0.5) / 12.0);
    f->length = 1;
  }
  for (int i = 0; i <= 10; ++i) {
    for (SpaceTimeField* f : {&k.c, &k.core}) f->rotations.push_back(i);
    for (int j = 0; j < 12; ++j) {
      const bool small = (j / 3) % 2 == 0;
      k.c.values.push_back(small ? 2.0 : 0.5);
      const double left = 0.9 - 0.05 * i, right = 0.7 - 0.05 * i;
      k.core.values.push_back(small ? 1.0 : (j < 6 ? left : right));
    }
  }
  return k;
}

TEST(RadialCore, LossTimesPerBandAndOverall) {
  const CoreCase k = core_case();
  const auto frames = detect_band_frames(k.c, BandOptions{1, 1, 2});
  const BandHistory h = follow_bands(frames, k.c.rotations);
  const CoreSummary s = radial_core(frames, h, k.core, 0.52);
  ASSERT_EQ(s.bands.size(), 2u);
  EXPECT_TRUE(s.bands[0].had_core);
  EXPECT_NEAR(s.bands[0].fraction[0], 0.9, 1e-12);
  EXPECT_DOUBLE_EQ(s.bands[0].loss_rotations, 8);
  EXPECT_DOUBLE_EQ(s.bands[1].loss_rotations, 4);
  EXPECT_DOUBLE_EQ(s.loss_rotations, 8);  // no L-band has a core from rotation 8 on
  EXPECT_TRUE(s.any_core);

  // With a lower threshold the left band keeps its core to the end: no overall loss.
  const CoreSummary low = radial_core(frames, h, k.core, 0.32);
  EXPECT_TRUE(std::isnan(low.bands[0].loss_rotations));
  EXPECT_DOUBLE_EQ(low.bands[1].loss_rotations, 8);  // 0.7 - 0.05 * 8 = 0.3 < 0.32 < 0.35
  EXPECT_TRUE(std::isnan(low.loss_rotations));
  // Above every value: no band ever had a core, so nothing is lost.
  const CoreSummary high = radial_core(frames, h, k.core, 0.95);
  EXPECT_FALSE(high.any_core);
  EXPECT_TRUE(std::isnan(high.loss_rotations));
}

TEST(RadialCore, EmptyCoreSlicesAreSkipped) {
  CoreCase k = core_case();
  // Slice 3 (in the left L-band) has an empty core in every frame: NaN, left out of the mean.
  for (std::size_t i = 0; i < k.core.n_t(); ++i) k.core.values[i * 12 + 3] = std::nan("");
  const auto frames = detect_band_frames(k.c, BandOptions{1, 1, 2});
  const CoreSummary s = radial_core(frames, follow_bands(frames, k.c.rotations), k.core, 0.52);
  EXPECT_NEAR(s.bands[0].fraction[0], 0.9, 1e-12);
}

// The line through the core breaks at its thinnest point: 24 slices, S [0,6) L [6,18) S [18,24).
// The L-band's core is 0.8 everywhere but at slice 12 (central), where it falls to 0.3 from
// rotation 5 on; its mean stays above the threshold 0.5 (11 x 0.8 + 0.3) / 12 = 0.76, so only the
// minimum tells the loss. A dip at slice 6 (its edge, outside the middle half) is not the centre's.
TEST(RadialCore, LossFromTheCentralMinimum) {
  CoreCase k;
  for (SpaceTimeField* f : {&k.c, &k.core}) {
    for (int j = 0; j < 24; ++j) f->z.push_back((j + 0.5) / 24.0);
    f->length = 1;
  }
  for (int i = 0; i <= 10; ++i) {
    for (SpaceTimeField* f : {&k.c, &k.core}) f->rotations.push_back(i);
    for (int j = 0; j < 24; ++j) {
      const bool small = j < 6 || j >= 18;
      k.c.values.push_back(small ? 2.0 : 0.5);
      k.core.values.push_back(small ? 1.0 : (j == 12 && i >= 5) || j == 6 ? 0.3 : 0.8);
    }
  }
  const auto frames = detect_band_frames(k.c, BandOptions{1, 1, 2});
  const CoreSummary s = radial_core(frames, follow_bands(frames, k.c.rotations), k.core, 0.5, 1);
  ASSERT_EQ(s.bands.size(), 1u);
  EXPECT_NEAR(s.bands[0].minimum[4], 0.8, 1e-12);  // the edge's dip is outside the central part
  EXPECT_NEAR(s.bands[0].minimum[5], 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(s.bands[0].loss_rotations, 5);
  EXPECT_TRUE(std::isnan(s.bands[0].mean_loss_rotations));
  EXPECT_DOUBLE_EQ(s.loss_rotations, 5);
  EXPECT_NEAR(s.strongest_minimum, 0.8, 1e-12);  // before the centre's fall
  // Averaged over 3 frames, the centre reads (0.8 + 0.3 + 0.3) / 3 at rotation 5, still below 0.5,
  // and (0.8 + 0.8 + 0.3) / 3 = 0.63 at rotation 4: the loss stays at 5.
  const CoreSummary smooth = radial_core(frames, follow_bands(frames, k.c.rotations), k.core, 0.5, 3);
  EXPECT_DOUBLE_EQ(smooth.bands[0].loss_rotations, 5);
}

}  // namespace
}  // namespace drumseg::fields
