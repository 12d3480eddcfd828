// Band events on noisy counts: a null field at a DEM run's counts and frame-to-frame correlation
// gives fewer than 0.01 false events per rotation, and bands a stated amount above the noise are
// found in at least 90 % of frames.
#include "fields/band_history.hpp"
#include "fields/noise_floor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace drumseg::fields;

namespace {

// Run B's slices: 83 over 0.40 m, 11,600 small and 1,450 large grains in all (v_L = 8 v_S).
constexpr int slices = 83;
constexpr double length = 0.40, small_per_slice = 11600.0 / slices, large_per_slice = 1450.0 / slices;

SpaceTimeField blank(int frames) {
  SpaceTimeField f;
  for (int j = 0; j < slices; ++j) f.z.push_back((j + 0.5) * length / slices);
  for (int t = 0; t < frames; ++t) f.rotations.push_back(0.1 * t);
  f.values.assign(static_cast<std::size_t>(frames) * slices, 0);
  f.length = length;
  return f;
}

// Counts around `profile` (the small count per slice, large grains filling the rest of each
// slice's volume), with the random mixture's sd and AR(1) correlation rho from frame to frame.
struct Noisy {
  SpaceTimeField small, sd;
};
Noisy noisy(const std::vector<double>& profile, int frames, double rho, unsigned seed) {
  Noisy out{blank(frames), blank(frames)};
  SpaceTimeField large = blank(frames);
  const double volume = small_per_slice + 8 * large_per_slice;
  for (int t = 0; t < frames; ++t)
    for (int j = 0; j < slices; ++j) {
      out.small.values[static_cast<std::size_t>(t) * slices + j] = profile[j];
      large.values[static_cast<std::size_t>(t) * slices + j] = (volume - profile[j]) / 8;
    }
  const MixtureNoise m = mixture_noise(out.small, large, 1, 8);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<double> e(slices);
  for (int j = 0; j < slices; ++j) e[j] = g(rng);
  for (int t = 0; t < frames; ++t)
    for (int j = 0; j < slices; ++j) {
      if (t > 0) e[j] = rho * e[j] + std::sqrt(1 - rho * rho) * g(rng);
      const std::size_t k = static_cast<std::size_t>(t) * slices + j;
      out.sd.values[k] = m.sd.values[k];
      out.small.values[k] += m.sd.values[k] * e[j];
    }
  return out;
}

std::size_t events_of(const Noisy& n) {
  const auto frames = lasting_band_frames(n.small, n.sd, BandOptions{});
  return follow_bands(frames, n.small.rotations).events.size();
}

}  // namespace

// 300 rotations of a mixed bed at 0.1-rotation frames: the campaign's null control is 300 rotations.
// A rate below 0.01 per rotation allows at most 2 events; each correlation is a separate trial.
TEST(BandEvents, NullFieldFalseEventRateBelowOnePerHundredRotations) {
  const std::vector<double> flat(slices, small_per_slice);
  for (const double rho : {0.0, 0.9, 0.99}) {
    const Noisy n = noisy(flat, 3000, rho, 17);
    EXPECT_LE(events_of(n), 2u) << "rho " << rho;
  }
}

// Nine bands of 9 or 10 slices, S and L alternating, each 30 % above or below the mean small count:
// a band's expected significance at run B's counts is 0.3 x 140 x sqrt(9.2) / 17.7 = 7.2, 1.45 times
// the threshold. Each band must be found (a detected band of its kind over its centre) in at
// least 90 % of the frames (the power), and the bands stay put, so events stay as rare as on the null.
TEST(BandEvents, BandsAboveTheNoiseAreFound) {
  std::vector<double> profile(slices);
  std::vector<int> band_of(slices);
  for (int j = 0; j < slices; ++j) {
    band_of[j] = std::min(8, j * 9 / slices);
    profile[j] = small_per_slice * (band_of[j] % 2 == 1 ? 0.7 : 1.3);
  }
  const Noisy n = noisy(profile, 1000, 0.9, 5);
  const auto frames = lasting_band_frames(n.small, n.sd, BandOptions{});
  for (int band = 0; band < 9; ++band) {
    int first = 0;
    while (band_of[first] != band) ++first;
    int last = first;
    while (last + 1 < slices && band_of[last + 1] == band) ++last;
    const double centre = n.small.z[(first + last) / 2];
    const BandKind kind = band % 2 == 1 ? BandKind::large : BandKind::small;
    int found = 0;
    for (const auto& bands : frames)
      for (const Band& b : bands) found += b.kind == kind && b.lower < centre && centre < b.upper;
    EXPECT_GE(found, 900) << "band " << band << ": frames where it is found, of 1000";
  }
  EXPECT_LE(follow_bands(frames, n.small.rotations).events.size(), 2u);
}
