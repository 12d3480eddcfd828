#include "fields/grain_tracking.hpp"

#include <gtest/gtest.h>

namespace drumseg::fields {
namespace {

Band band(BandKind k, double lo, double hi) { return {k, lo, hi, 0, 0}; }

Snapshot snapshot(double rot, const std::vector<double>& z_large, const std::vector<std::int64_t>& ids) {
  Snapshot s;
  s.rotations = rot;
  s.z = z_large;
  s.id = ids;
  s.species.assign(z_large.size(), 1);
  s.z.push_back(0.05);  // one small grain, never counted
  s.id.push_back(999);
  s.species.push_back(0);
  return s;
}

TEST(GrainTracking, NearestLargeBand) {
  const std::vector<Band> b{band(BandKind::small, 0, 1), band(BandKind::large, 1, 2), band(BandKind::small, 2, 3),
                            band(BandKind::large, 3, 4)};
  EXPECT_EQ(large_band_at(1.5, b), 0);
  EXPECT_EQ(large_band_at(2.4, b), 0);  // in the S-band, 0.4 from the first L-band, 0.6 from the second
  EXPECT_EQ(large_band_at(2.6, b), 1);
  EXPECT_EQ(large_band_at(0.1, b), 0);
  EXPECT_EQ(large_band_at(1.0, std::vector<Band>{band(BandKind::small, 0, 2)}), -1);
}

TEST(GrainTracking, CompositionAfterAMerging) {
  // Origin: three L-bands, grains 0-3 in the left, 4-7 in the middle, 8-11 in the right.
  const std::vector<Band> before{band(BandKind::small, 0, 1), band(BandKind::large, 1, 2), band(BandKind::small, 2, 3),
                                 band(BandKind::large, 3, 4), band(BandKind::small, 4, 5), band(BandKind::large, 5, 6),
                                 band(BandKind::small, 6, 7)};
  // After: the middle and right L-bands merged into [3, 6]; one middle grain (id 4) went left.
  const std::vector<Band> after{band(BandKind::small, 0, 1), band(BandKind::large, 1, 2.5), band(BandKind::small, 2.5, 3),
                                band(BandKind::large, 3, 6), band(BandKind::small, 6, 7)};
  std::vector<std::int64_t> ids;
  std::vector<double> z0, z1;
  for (int g = 0; g < 12; ++g) {
    ids.push_back(g);
    z0.push_back(1.5 + 2 * (g / 4) + 0.1 * (g % 4));
    z1.push_back(g < 4 || g == 4 ? 1.5 : 3.5 + 0.2 * g);
  }
  // The later snapshot lists the grains in another order: matching is by id.
  std::vector<double> z1r(z1.rbegin(), z1.rend());
  std::vector<std::int64_t> idr(ids.rbegin(), ids.rend());
  const std::vector<Snapshot> snaps{snapshot(40, z0, ids), snapshot(110, z1r, idr)};
  const Tracking t = track_grains(snaps, 0, {before, after});
  ASSERT_EQ(t.origin_bands.size(), 3u);
  ASSERT_EQ(t.later.size(), 1u);
  const Composition& c = t.later[0];
  ASSERT_EQ(c.bands.size(), 2u);
  // Left final band: 4 left grains + 1 middle grain.
  EXPECT_DOUBLE_EQ(c.by_origin[0][0], 4.0 / 5);
  EXPECT_DOUBLE_EQ(c.by_origin[0][1], 1.0 / 5);
  EXPECT_DOUBLE_EQ(c.by_origin[0][2], 0);
  // Right final band: 3 middle + 4 right grains.
  EXPECT_DOUBLE_EQ(c.by_origin[1][1], 3.0 / 7);
  EXPECT_DOUBLE_EQ(c.by_origin[1][2], 4.0 / 7);
  // Where the middle band's grains went: 1/4 left, 3/4 right.
  EXPECT_DOUBLE_EQ(c.destination[1][0], 0.25);
  EXPECT_DOUBLE_EQ(c.destination[1][1], 0.75);
  EXPECT_DOUBLE_EQ(c.destination[0][0], 1.0);
  EXPECT_EQ(t.origin_of.back(), -1);  // the small grain has no origin
}

// An S-band that is not at a wall splits and feeds both neighbours (paper, run A): small grains
// 0-3 in the left S-band, 4-7 in the middle one, 8-11 in the right; the middle S-band is gone later,
// two of its grains in each neighbour. Large grains are not counted.
TEST(GrainTracking, SmallGrainsOfASplittingSBand) {
  const std::vector<Band> before{band(BandKind::small, 0, 1), band(BandKind::large, 1, 2), band(BandKind::small, 2, 3),
                                 band(BandKind::large, 3, 4), band(BandKind::small, 4, 5)};
  const std::vector<Band> after{band(BandKind::small, 0, 2), band(BandKind::large, 2, 3), band(BandKind::small, 3, 5)};
  Snapshot s0, s1;
  for (int g = 0; g < 12; ++g) {
    for (Snapshot* s : {&s0, &s1}) s->id.push_back(g), s->species.push_back(0);
    s0.z.push_back(0.5 + 2 * (g / 4) + 0.1 * (g % 4));
    s1.z.push_back(g < 4 || g == 4 || g == 5 ? 0.5 + 0.1 * g : 4.0);
  }
  for (Snapshot* s : {&s0, &s1}) s->id.push_back(100), s->species.push_back(1), s->z.push_back(2.5);
  s0.rotations = 40;
  s1.rotations = 75;
  const Tracking t = track_grains({s0, s1}, 0, {before, after}, BandKind::small);
  EXPECT_EQ(t.kind, BandKind::small);
  ASSERT_EQ(t.origin_bands.size(), 3u);
  ASSERT_EQ(t.later[0].bands.size(), 2u);
  EXPECT_DOUBLE_EQ(t.later[0].destination[1][0], 0.5);  // the middle S-band's grains: half left,
  EXPECT_DOUBLE_EQ(t.later[0].destination[1][1], 0.5);  // half right
  EXPECT_DOUBLE_EQ(t.later[0].destination[0][0], 1.0);
  EXPECT_DOUBLE_EQ(t.later[0].destination[2][1], 1.0);
  EXPECT_EQ(t.origin_of.back(), -1);  // the large grain
}

}  // namespace
}  // namespace drumseg::fields
