// The filled, rotating drum: filling counts and overlaps, the bed following the wall before it
// avalanches, and a steady bed angle in steady rotation.
#include "dem/engine.hpp"
#include "dem/fill.hpp"
#include "dem/observe.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace drumseg::dem;

namespace {

Scene tiny_scene(double mu) {
  Scene s = load_scene(DRUMSEG_SOURCE_DIR "/tests/scenes/tiny.toml", {});
  s.friction = {mu, mu, mu, mu, mu, -1, -1};
  return s;
}

double com_angle(const Engine& e, const Scene& s) {
  return observe(e.particles(), 6, s.drum.length, s.output.core_fraction, 1.0).bed.com_angle;
}

TEST(Filling, RequestedCountsAndNoOverlapAtInsertion) {
  Scene s = tiny_scene(0.5);
  Engine e(engine_config(s));
  insert_grains(e, s);
  const Particles& p = e.particles();
  std::int64_t n_small = 0, n_large = 0;
  for (std::size_t i = 0; i < p.size(); ++i) (p.species[i] == small ? n_small : n_large)++;
  EXPECT_EQ(n_small, 240);
  EXPECT_EQ(n_large, 30);
  EXPECT_EQ(e.contact_stats().max_overlap, 0.0);  // random sequential addition leaves gaps
}

TEST(Filling, SettledBedOverlapsStayBelowOnePercent) {
  // With the paper's soft springs a grain under a bed of depth h sinks by about rho g h A / k:
  // 1-2 % of R_S at the bottom of a few centimetres of bed, physics rather than a filling
  // defect. Ten times stiffer springs (k0 = 4000 N/m) bring that to ~0.2 %; the 1 % bound then
  // checks that settling leaves no residue of the pouring impacts.
  // The time to settle follows the pouring's chaotic history: 0.27 s, or beyond tiny.toml's
  // 0.3 s after a last-bit change of rounding in the force loops. The bound here is on the
  // overlaps, so settling gets twice the time.
  Scene s = tiny_scene(0.5);
  s.contact.k0 = 4000;
  s.fill.max_settle_time = 0.6;
  Engine e(engine_config(s));
  insert_grains(e, s);
  const SettleReport rep = settle(e, s);
  EXPECT_TRUE(rep.settled);
  EXPECT_LT(e.contact_stats().max_overlap, 0.01);
}

double angle_after(double mu, double rotations) {
  const Scene s = tiny_scene(mu);
  Engine e(engine_config(s));
  insert_grains(e, s);
  settle(e, s);
  const double a0 = com_angle(e, s);
  const double omega = 2 * std::numbers::pi * s.drum.rotation_rate;
  e.set_omega(omega);
  const std::int64_t steps = std::llround(rotations / (s.drum.rotation_rate * e.dt()));
  for (std::int64_t k = 0; k < steps; ++k) e.step();
  return (com_angle(e, s) - a0) / (omega * steps * e.dt());
}

TEST(RotatingBed, GrainsFollowTheWallBeforeAvalanching) {
  // In the first tenth of a rotation a frictional bed turns with the drum (solid-body
  // rotation): its centre of mass turns by Omega t. Without a tangential spring there is no
  // static friction and the bed creeps back a little (measured 8 % lag at mu = 2); a bed with
  // mu = 0.1 slips and lags by about 40 %.
  EXPECT_GT(angle_after(2.0, 0.1), 0.85);
  EXPECT_LT(angle_after(0.1, 0.1), 0.7);
}

TEST(RotatingBed, SteadyRotationHoldsTheBedAtAConstantAngle) {
  // After a rotation of transient the bed avalanches intermittently about a fixed angle:
  // the mean centre-of-mass angle over two successive half rotations agrees to within the
  // avalanche swing averaged over ~5 avalanches (measured swing +-0.09 rad).
  const Scene s = tiny_scene(0.5);
  Engine e(engine_config(s));
  insert_grains(e, s);
  settle(e, s);
  const double omega = 2 * std::numbers::pi * s.drum.rotation_rate;
  e.set_omega(omega);
  const std::int64_t per_rotation = std::llround(1 / (s.drum.rotation_rate * e.dt()));
  double window[2] = {0, 0};
  int samples[2] = {0, 0};
  for (std::int64_t k = 0; k < 2 * per_rotation; ++k) {
    e.step();
    if (k >= per_rotation && k % 500 == 0) {
      const int w = k < 3 * per_rotation / 2 ? 0 : 1;
      window[w] += com_angle(e, s);
      ++samples[w];
    }
  }
  const double first = window[0] / samples[0], second = window[1] / samples[1];
  EXPECT_GT(first, 0.2);  // lifted towards the rising wall
  EXPECT_NEAR(first, second, 0.05);
}

}  // namespace
