#include "fields/band_history.hpp"
#include "fields/bands.hpp"
#include "fields/coarsening.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace drumseg::fields {
namespace {

std::vector<double> centres(std::size_t n, double length) {
  std::vector<double> z(n);
  for (std::size_t i = 0; i < n; ++i) z[i] = length * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
  return z;
}

// A two-level profile: `high` on the slices in [lo, hi), `low` elsewhere.
std::vector<double> levels(std::size_t n, const std::vector<std::pair<std::size_t, std::size_t>>& high_runs) {
  std::vector<double> p(n, 1.0);
  for (auto [lo, hi] : high_runs)
    for (std::size_t i = lo; i < hi; ++i) p[i] = 3.0;
  return p;
}

TEST(Bands, KnownBandsWithInterpolatedEdges) {
  // 20 slices of 1 cm; S-bands on slices 0-4 (wall), 10-14. Mean = (10*3 + 10*1)/20 = 2, exactly
  // halfway between the levels, so each edge lies halfway between the two slice centres next to it.
  const double length = 0.2;
  const auto z = centres(20, length);
  const auto bands = detect_bands(levels(20, {{0, 5}, {10, 15}}), z, length, 2);
  ASSERT_EQ(bands.size(), 4u);
  const char expected[] = {'S', 'L', 'S', 'L'};
  const double edges[] = {0.0, 0.05, 0.10, 0.15, 0.20};
  for (std::size_t b = 0; b < 4; ++b) {
    EXPECT_EQ(letter(bands[b].kind), expected[b]);
    EXPECT_NEAR(bands[b].lower, edges[b], 1e-12);
    EXPECT_NEAR(bands[b].upper, edges[b + 1], 1e-12);
  }
  EXPECT_EQ(bands[2].first_slice, 10u);
  EXPECT_EQ(bands[2].last_slice, 14u);
  EXPECT_NEAR(bands[2].position(), 0.125, 1e-12);
  EXPECT_NEAR(bands[2].width(), 0.05, 1e-12);
}

TEST(Bands, EdgeFollowsTheProfileBetweenSlices) {
  // Mean 12 / 6 = 2; the edges are where the straight lines between slice centres cross 2.
  const std::vector<double> p{4, 4, 1, 0, 0, 3};
  const auto z = centres(6, 0.06);
  const auto bands = detect_bands(p, z, 0.06, 1);
  ASSERT_EQ(bands.size(), 3u);
  // Between slice 1 (z = 0.015, 4) and slice 2 (z = 0.025, 1): 2 is reached 2/3 of the way.
  EXPECT_NEAR(bands[0].upper, 0.015 + 0.01 * 2.0 / 3.0, 1e-12);
  // Between slice 4 (0.045, 0) and 5 (0.055, 3): 2/3 of the way.
  EXPECT_NEAR(bands[1].upper, 0.045 + 0.01 * 2.0 / 3.0, 1e-12);
  EXPECT_EQ(letter(bands[2].kind), 'S');
  EXPECT_EQ(bands[2].upper, 0.06);
}

TEST(Bands, NarrowRunsAreAbsorbed) {
  // A single high slice inside a wide L-band is noise at min width 2, a band at min width 1.
  const auto p = levels(20, {{0, 6}, {12, 13}, {16, 20}});
  const auto z = centres(20, 1.0);
  EXPECT_EQ(detect_bands(p, z, 1.0, 2).size(), 3u);  // S L S
  EXPECT_EQ(detect_bands(p, z, 1.0, 1).size(), 5u);  // S L S L S
}

TEST(Bands, WallBandsAreReported) {
  const auto z = centres(20, 1.0);
  SpaceTimeField f;
  f.z = z;
  f.length = 1.0;
  f.rotations = {0, 1};
  const auto a = levels(20, {{0, 5}, {15, 20}});  // S L S: S at both walls
  const auto b = levels(20, {{5, 15}});           // L S L: L at both walls
  f.values = a;
  f.values.insert(f.values.end(), b.begin(), b.end());
  BandOptions none{1, 1, 2};
  const auto frames = detect_band_frames(f, none);
  const Coarsening c = coarsening(frames, f.rotations, {0.5, 0.5});
  EXPECT_EQ(c.left_wall, 'L');
  EXPECT_EQ(c.right_wall, 'L');
  EXPECT_DOUBLE_EQ(c.left_wall_small_share, 0.5);
  EXPECT_EQ(letter(frames[0].front().kind), 'S');
  EXPECT_EQ(letter(frames[0].back().kind), 'S');
}

// Frames of a scripted history on 30 slices: S L S L S, then the middle S-band dies (the two
// L-bands merge), then a new S-band is born inside the merged L-band.
SpaceTimeField scripted_history() {
  SpaceTimeField f;
  f.z = centres(30, 0.3);
  f.length = 0.3;
  const std::vector<std::vector<std::pair<std::size_t, std::size_t>>> script = {
      {{0, 5}, {13, 17}, {25, 30}}, {{0, 5}, {13, 17}, {25, 30}}, {{0, 5}, {14, 16}, {25, 30}},
      {{0, 5}, {25, 30}},           {{0, 5}, {25, 30}},           {{0, 5}, {9, 12}, {25, 30}},
      {{0, 5}, {9, 12}, {25, 30}}};
  for (std::size_t i = 0; i < script.size(); ++i) {
    f.rotations.push_back(static_cast<double>(i));
    const auto p = levels(30, script[i]);
    f.values.insert(f.values.end(), p.begin(), p.end());
  }
  return f;
}

TEST(BandHistory, MergingDeathAndBirthAtTheirFrames) {
  const SpaceTimeField f = scripted_history();
  const auto frames = detect_band_frames(f, BandOptions{1, 1, 2});
  const BandHistory h = follow_bands(frames, f.rotations);
  std::vector<std::string> seen;
  for (const BandEvent& e : h.events)
    seen.push_back(std::string(name(e.type)) + letter(e.kind) + std::to_string(static_cast<int>(e.rotations)));
  // Frame 3: the middle S-band dies and the two L-bands merge into one.
  // Frame 5: an S-band is born inside the merged L-band, which splits in two.
  const std::vector<std::string> expected = {"deathS3", "mergingL3", "birthS5", "splittingL5"};
  EXPECT_EQ(seen, expected);
  const BandEvent& merge = h.events[1];
  EXPECT_EQ(merge.from.size(), 2u);
  EXPECT_EQ(merge.to.size(), 1u);
  EXPECT_NEAR(merge.position, 0.15, 1e-12);  // the merged L-band spans slices 5..24
  EXPECT_NEAR(h.events[2].position, 0.105, 0.005 + 1e-12);  // born on slices 9-11 (edges within half a slice)
  // The wall S-bands are one track each from the first frame to the last.
  EXPECT_EQ(h.tracks[h.track_of[0][0]].position.size(), f.n_t());
  EXPECT_EQ(h.track_of[6][0], h.track_of[0][0]);
  EXPECT_EQ(h.track_of[6].back(), h.track_of[0].back());
}

TEST(Coarsening, ArrestIsTheLastChangeOfTheBandCount) {
  const SpaceTimeField f = scripted_history();
  const auto frames = detect_band_frames(f, BandOptions{1, 1, 2});
  // Delta_seg constant from frame 2 on: its plateau starts there, N last changes at frame 5.
  const std::vector<double> delta{0.2, 0.4, 0.6, 0.6, 0.6, 0.6, 0.6};
  const Coarsening c = coarsening(frames, f.rotations, delta, {0.05, 0.1, 0.2});
  const std::vector<int> n{5, 5, 5, 3, 3, 5, 5};
  EXPECT_EQ(c.count, n);
  EXPECT_DOUBLE_EQ(c.last_change_rotations, 5);
  EXPECT_DOUBLE_EQ(c.plateau_start_rotations, 2);
  EXPECT_DOUBLE_EQ(c.arrest_rotations, 5);
  EXPECT_FALSE(c.arrested);  // held 1 rotation, less than 0.2 of the 6 analysed
  EXPECT_TRUE(coarsening(frames, f.rotations, delta, {0.05, 0.1, 0.1}).arrested);  // 1 >= 0.1 * 6
  // A Delta_seg still rising at the end puts the plateau, and so the arrest, at the last frame.
  const std::vector<double> rising{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7};
  const Coarsening r = coarsening(frames, f.rotations, rising, {0.05, 0.1, 0.1});
  EXPECT_DOUBLE_EQ(r.plateau_start_rotations, 6);
  EXPECT_FALSE(r.arrested);
}

}  // namespace
}  // namespace drumseg::fields
