// The random mixture's noise and Delta_seg floor (fields/noise_floor.hpp) against a direct
// simulation of that mixture: grains of random species stacked into each slice until its solid
// volume is filled.
#include "fields/metrics.hpp"
#include "fields/noise_floor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace drumseg::fields;

namespace {

// One frame of run B's contents: 83 slices of 140 small and 17.5 large grains on average, the
// slices' volumes varying by +-10 % (a bed's packing).
struct Frame {
  SpaceTimeField small, large;
};
Frame run_b_frame() {
  Frame f;
  for (SpaceTimeField* x : {&f.small, &f.large}) {
    for (int j = 0; j < 83; ++j) x->z.push_back((j + 0.5) * 0.4 / 83);
    x->rotations = {0};
    x->length = 0.4;
  }
  for (int j = 0; j < 83; ++j) {
    const double scale = 1 + 0.1 * std::sin(j);
    f.small.values.push_back(140 * scale);
    f.large.values.push_back(17.5 * scale);
  }
  return f;
}

// Small grains among those that fill `volume` (in small-grain volumes; a large one is 8), each
// small with probability p: the grain that overfills the slice is kept with the chance that its
// centre falls inside, its volume's share of the remainder.
int fill(double volume, double p, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u;
  int small = 0;
  double v = 0;
  while (true) {
    const bool is_small = u(rng) < p;
    const double g = is_small ? 1 : 8;
    if (v + g > volume && u(rng) > (volume - v) / g) return small;
    v += g;
    small += is_small;
    if (v >= volume) return small;
  }
}

}  // namespace

// The count's sd within 3 % of the simulated one (2,000 fills: its standard error is 1.6 %), and
// the expected Delta_seg within 3 % of the simulated mean (its standard error 0.3 %; the rest is
// the normal approximation to a skewed count).
TEST(NoiseFloor, MatchesASimulatedRandomMixture) {
  const Frame f = run_b_frame();
  const MixtureNoise m = mixture_noise(f.small, f.large, 1, 8);
  const double p = 11620.0 / (11620.0 + 1452.5);
  std::mt19937_64 rng(3);
  const double volume0 = f.small.values[0] + 8 * f.large.values[0];
  double sum = 0, sum2 = 0;
  const int fills = 2000;
  for (int k = 0; k < fills; ++k) {
    const double n = fill(volume0, p, rng);
    sum += n, sum2 += n * n;
  }
  const double mean = sum / fills, sd = std::sqrt(sum2 / fills - mean * mean);
  EXPECT_NEAR(m.mean.values[0], mean, 0.01 * mean);
  EXPECT_NEAR(m.sd.values[0], sd, 0.03 * sd);

  const SegregationFloor floor = segregation_floor(m);
  double simulated = 0;
  const int draws = 400;
  for (int k = 0; k < draws; ++k) {
    std::vector<double> n;
    for (int j = 0; j < 83; ++j) n.push_back(fill(f.small.values[j] + 8 * f.large.values[j], p, rng));
    simulated += segregation(n).total / draws;
  }
  EXPECT_NEAR(floor.total[0], simulated, 0.03 * simulated);
  EXPECT_GT(floor.total[0], 0.05);  // the packing's +-10 % alone would give about 0.064
}
