// The radial core as the observers define it: per slice, from the slice's own bed geometry.
#include "dem/observe.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

using namespace drumseg::dem;

namespace {

constexpr double rs = 2.4e-3, rl = 4.8e-3;
constexpr int slices = 7;
constexpr double length = 7 * 0.01;  // 1 cm slices

struct Bed {
  double cx, cy, tilt;  // centre and the inclination of its long axis
  double a = 0.06, b = 0.025;
};

void add(Particles& p, double x, double y, double z, bool is_small) {
  const std::size_t i = p.size();
  p.resize(i + 1);
  p.x[i] = x;
  p.y[i] = y;
  p.z[i] = z;
  p.radius[i] = is_small ? rs : rl;
  p.species[i] = is_small ? small : large;
  p.id[i] = static_cast<std::int64_t>(i);
  p.inv_mass[i] = p.inv_inertia[i] = 1;
}

// Grains on rings of elliptic radius q (q a cos phi, q b sin phi) in the bed's frame, evenly in phi,
// so that the bed's density depends on q alone: its centroid is the centre and its covariance is
// diagonal with ratio a^2 : b^2 in its own frame, and the Mahalanobis distance orders grains by q.
// Rings with q < q_core hold small grains. Returns the small grains' volume per slice.
double ring_bed(Particles& p, const Bed& bed, int slice, double q_core) {
  const double c = std::cos(bed.tilt), s = std::sin(bed.tilt);
  double small_volume = 0;
  const double z = (slice + 0.5) * length / slices;
  for (int k = 1; k <= 12; ++k) {
    const double q = k / 12.5;
    const bool is_small = q < q_core;
    const int points = 8 + 2 * k;
    for (int j = 0; j < points; ++j) {
      const double phi = 2 * std::numbers::pi * (j + 0.5 * k) / points;
      const double u = q * bed.a * std::cos(phi), v = q * bed.b * std::sin(phi);
      add(p, bed.cx + c * u - s * v, bed.cy + s * u + c * v, z, is_small);
      if (is_small) small_volume += rs * rs * rs;
    }
  }
  return small_volume;
}

double slice_volume(const SliceFrame& f, int s) {
  return f.n_small[s] * rs * rs * rs + f.n_large[s] * rl * rl * rl;
}

}  // namespace

// Two beds along the drum, shifted and tilted differently (slice 3 empty between them): each
// slice's core is exactly its small-grain rings, with no large grain, when core_fraction is the
// small grains' share (less half a small grain, so the comparison acc < target is not a tie).
// A core from the whole drum's centroid would sit between the two beds and take large grains.
TEST(Observe, CoreFollowsEachSlicesOwnBed) {
  Particles p;
  const Bed left{0.0, -0.05, 0.3}, right{0.035, -0.035, 0.9};
  double small_volume = 0;
  for (int s : {0, 1, 2}) small_volume = ring_bed(p, left, s, 0.45);
  for (int s : {4, 5, 6}) ring_bed(p, right, s, 0.45);
  Observation whole = observe(p, slices, length, 0.3, 1.0);
  const double fraction = (small_volume - 0.5 * rs * rs * rs) / slice_volume(whole.slices, 0);
  const Observation o = observe(p, slices, length, fraction, 1.0);
  for (int s : {0, 1, 2, 4, 5, 6}) {
    EXPECT_GT(o.slices.n_small[s], 0) << "slice " << s;
    EXPECT_EQ(o.slices.n_small_core[s], o.slices.n_small[s]) << "slice " << s;
    EXPECT_EQ(o.slices.n_large_core[s], 0) << "slice " << s;
    EXPECT_EQ(o.slices.n_small_shell[s], 0) << "slice " << s;
  }
  EXPECT_EQ(o.slices.n_small[3] + o.slices.n_large[3], 0);
  EXPECT_DOUBLE_EQ(o.bed.core_small, 1.0);
}

// A rigid motion of one bed (a random cloud) leaves every slice's core unchanged; each slice's
// core holds core_fraction of its solid volume, overshooting by less than one grain.
TEST(Observe, CoreInvariantUnderOneBedsRigidMotionAndHoldsItsShare) {
  const auto cloud = [&](double angle, double dx, double dy) {
    Particles p;
    std::mt19937_64 local(11);
    std::uniform_real_distribution<double> w(-1, 1);
    const double c = std::cos(angle), s = std::sin(angle);
    for (int s_i = 0; s_i < slices; ++s_i)
      for (int k = 0; k < 60; ++k) {
        const double x = 0.05 * w(local), y = 0.02 * w(local), z = (s_i + 0.5 + 0.4 * w(local)) * length / slices;
        const bool is_small = w(local) > 0;
        const bool moved = s_i >= 4;
        add(p, moved ? c * x - s * y + dx : x, moved ? s * x + c * y + dy : y - 0.05, z, is_small);
      }
    return p;
  };
  const double share = 0.3;
  const Observation a = observe(cloud(0.0, 0.0, -0.05), slices, length, share, 1.0);
  const Observation b = observe(cloud(0.7, 0.03, -0.02), slices, length, share, 1.0);
  for (int s = 0; s < slices; ++s) {
    if (s == 3 || s == 4) continue;  // they pool moved and unmoved grains
    EXPECT_EQ(a.slices.n_small_core[s], b.slices.n_small_core[s]) << "slice " << s;
    EXPECT_EQ(a.slices.n_large_core[s], b.slices.n_large_core[s]) << "slice " << s;
  }
  for (int s = 0; s < slices; ++s) {
    const double core = a.slices.n_small_core[s] * rs * rs * rs + a.slices.n_large_core[s] * rl * rl * rl;
    EXPECT_GE(core, share * slice_volume(a.slices, s)) << "slice " << s;
    EXPECT_LT(core, share * slice_volume(a.slices, s) + rl * rl * rl) << "slice " << s;
    EXPECT_EQ(a.slices.n_small_core[s] + a.slices.n_small_shell[s], a.slices.n_small[s]);
    EXPECT_EQ(a.slices.n_large_core[s] + a.slices.n_large_shell[s], a.slices.n_large[s]);
  }
}
