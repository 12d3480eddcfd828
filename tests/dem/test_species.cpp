// A grain's species, not its radius, picks its contact law: with equal radii (a friction-only
// mixture, an equal-size control), each kind of contact takes the friction of the table that
// `drumseg contacts` prints (make_contact_table), grain against grain and grain against the
// cylinder, and two runs that differ only in friction.LL differ.
#include "dem/engine.hpp"
#include "dem/fill.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

using namespace drumseg::dem;

namespace {

constexpr double radius = 2e-3;

Scene equal_radii_scene() {
  Scene s;
  s.grains.small_radius = radius;
  s.grains.large_radius = radius;
  s.friction.SS = 0.1;
  s.friction.SL = 0.5;
  s.friction.LL = 0.9;
  s.friction.SW = 0.2;
  s.friction.LW = 0.7;
  return s;
}

// The grain of identity `id` (the engine sorts its grains).
std::size_t index_of(const Particles& p, std::int64_t id) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.id[i] == id) return i;
  ADD_FAILURE() << "no grain " << id;
  return 0;
}

// The tangential and normal parts of a force along the unit normal (nx, ny, nz).
struct Split {
  double normal, tangential;
};
Split split(const Particles& p, std::size_t i, double nx, double ny, double nz) {
  const double fn = p.fx[i] * nx + p.fy[i] * ny + p.fz[i] * nz;
  const double tx = p.fx[i] - fn * nx, ty = p.fy[i] - fn * ny, tz = p.fz[i] - fn * nz;
  return {std::abs(fn), std::hypot(tx, ty, tz)};
}

TEST(Species, EqualRadiiPairsTakeTheirSpeciesFriction) {
  const Scene s = equal_radii_scene();
  EngineConfig cfg = engine_config(s);
  cfg.gravity = {0, 0, 0};
  Engine e(cfg);
  // Three pairs far apart along the axis, each overlapping by delta along x, the second grain
  // sliding past the first at 1 m/s in y: gamma_t |v_s| as applied is above mu F_n (asserted below),
  // so the friction is on its Coulomb branch and |F_t| / F_n is mu itself.
  const double delta = 2e-5, speed = 1.0;
  const Species kinds[3][2] = {{small, small}, {small, large}, {large, large}};
  for (int k = 0; k < 3; ++k) {
    const double z = 0.1 + 0.1 * k;
    e.add(kinds[k][0], 0, 0, z, 2 * k);
    e.add(kinds[k][1], 2 * radius - delta, 0, z, 2 * k + 1);
  }
  e.rebuild();
  Particles& p = e.particles();
  for (int k = 0; k < 3; ++k) p.vy[index_of(p, 2 * k + 1)] = speed;
  e.compute_forces();
  const ContactTable& table = cfg.table;
  const double mu[3] = {table.summary[0].c.mu, table.summary[1].c.mu, table.summary[2].c.mu};  // SS, SL, LL
  EXPECT_EQ(mu[0], 0.1);
  EXPECT_EQ(mu[1], 0.5);
  EXPECT_EQ(mu[2], 0.9);
  for (int k = 0; k < 3; ++k) {
    ASSERT_LT(table.summary[k].c.mu * table.summary[k].c.k * delta, table.summary[k].c.gamma_t * speed);
    const Split f = split(p, index_of(p, 2 * k), 1, 0, 0);
    // The normal force is k delta + gamma d(delta)/dt with no approach: the table's k. Equal radii
    // and masses give every pair the same stiffness; the pair law's rounding (1 / r, then products)
    // is within a few ulps: 1e-12 of the force.
    EXPECT_NEAR(f.normal, table.summary[k].c.k * delta, 1e-12 * f.normal) << table.summary[k].name;
    EXPECT_NEAR(f.tangential / f.normal, mu[k], 1e-12) << table.summary[k].name;
  }
}

TEST(Species, EqualRadiiGrainsTakeTheirSpeciesWallFriction) {
  const Scene s = equal_radii_scene();
  EngineConfig cfg = engine_config(s);
  cfg.gravity = {0, 0, 0};
  Engine e(cfg);
  // A grain of each species pressed into the cylinder by delta, either side of its bottom, halfway
  // along, the drum turning so that the wall slides under them at omega R_d: the Coulomb branch
  // again (asserted below).
  const double delta = 2e-5, speed = 0.6, omega = speed / cfg.drum_radius;
  const double rho = cfg.drum_radius - radius + delta, angle = 0.2;
  e.add(small, -rho * std::sin(angle), -rho * std::cos(angle), 0.5 * cfg.drum_length, 0);
  e.add(large, rho * std::sin(angle), -rho * std::cos(angle), 0.5 * cfg.drum_length, 1);
  e.set_omega(omega);
  e.rebuild();
  e.compute_forces();
  const Particles& p = e.particles();
  const ContactTable& table = cfg.table;
  for (const auto& [id, mu] : {std::pair{0, table.summary[3].c.mu}, std::pair{1, table.summary[4].c.mu}}) {
    const PairCoefficients& c = table.summary[3 + id].c;
    ASSERT_LT(c.mu * c.k * delta, c.gamma_t * speed);
    const std::size_t i = index_of(p, id);
    const double rho = std::hypot(p.x[i], p.y[i]);
    const Split f = split(p, i, p.x[i] / rho, p.y[i] / rho, 0);
    EXPECT_NEAR(f.tangential / f.normal, mu, 1e-12) << "grain " << id;
  }
  EXPECT_EQ(table.summary[3].c.mu, 0.2);
  EXPECT_EQ(table.summary[4].c.mu, 0.7);
}

// The state of a filled and settled drum of equal radii.
Particles settled(double mu_ll) {
  Scene s = load_scene(DRUMSEG_SOURCE_DIR "/tests/scenes/tiny.toml", {});
  s.grains.large_radius = s.grains.small_radius;
  s.grains.n_small = 150;
  s.grains.n_large = 120;
  s.friction.LL = mu_ll;
  s.fill.max_settle_time = 0.1;
  Engine e(engine_config(s));
  insert_grains(e, s);
  settle(e, s);
  return e.particles();
}

TEST(Species, EqualRadiiRunsWithAnotherLLFrictionDiffer) {
  const Particles a = settled(0.9), b = settled(0.1), c = settled(0.9);
  ASSERT_EQ(a.size(), b.size());
  const auto same = [](const Particles& u, const Particles& v) {
    return std::memcmp(u.x.data(), v.x.data(), u.size() * sizeof(double)) == 0 &&
           std::memcmp(u.vx.data(), v.vx.data(), u.size() * sizeof(double)) == 0;
  };
  EXPECT_TRUE(same(a, c));   // the run is deterministic, so a difference is the friction's
  EXPECT_FALSE(same(a, b));  // told apart by species, not by their (equal) radii
}

}  // namespace
