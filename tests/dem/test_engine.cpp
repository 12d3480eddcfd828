// The engine against classical mechanics: a sphere sliding then rolling on a rough plane, a
// sphere on an incline below and above its friction angle, energy conservation of elastic
// frictionless grains, and the rotating bed.
#include "dem/engine.hpp"
#include "dem/fill.hpp"
#include "dem/observe.hpp"

#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>
#include <limits>
#include <numbers>

using namespace drumseg::dem;

namespace {

constexpr double g = 9.81;

// One small grain resting on the end cap z = 0 (the "plane"), gravity into the cap, tilted by
// `tilt` towards +x. The cylinder is far away and the cap does not move.
struct PlaneSetup {
  Engine engine;
  double dt, mass, radius;
};

PlaneSetup grain_on_plane(Tangential mode, double mu, double tilt) {
  Scene s;
  s.contact.tangential = mode;
  s.friction.S_cap = mu;
  EngineConfig cfg = engine_config(s);
  cfg.drum_radius = 1.0;
  cfg.drum_length = 0.1;
  cfg.caps_rotate = false;
  cfg.gravity = {g * std::sin(tilt), 0, -g * std::cos(tilt)};
  Engine e(cfg);
  const double m = cfg.species.mass[small], r = cfg.species.radius[small];
  // Start at the static overlap so the normal force is steady from the first step.
  const double k = cfg.table.cap[small].k;
  e.add(small, 0, 0, r - m * g * std::cos(tilt) / k, 0);
  e.rebuild();
  e.compute_forces();
  return {std::move(e), cfg.table.dt, m, r};
}

class Plane : public ::testing::TestWithParam<Tangential> {};

TEST_P(Plane, SlidingSphereDeceleratesAtMuGThenRollsAtFiveSevenths) {
  const double mu = 0.5, v0 = 0.5;
  PlaneSetup p = grain_on_plane(GetParam(), mu, 0.0);
  Particles& q = p.engine.particles();
  q.vx[0] = v0;
  const double t_slip = 2 * v0 / (7 * mu * g);  // classical: slip ends when v = R w
  const std::int64_t half = std::llround(0.5 * t_slip / p.dt), total = std::llround(2 * t_slip / p.dt);
  // The slip's end falls inside one step, and in the explicit mode the chattering viscous
  // branch moves the centre by up to mu g dt per step: a few mu g dt is the resolution.
  const double tol = 3 * mu * g * p.dt;
  for (std::int64_t s = 0; s < half; ++s) p.engine.step();
  EXPECT_NEAR(q.vx[0], v0 - mu * g * half * p.dt, tol);
  for (std::int64_t s = half; s < total; ++s) p.engine.step();
  EXPECT_NEAR(q.vx[0], 5.0 / 7.0 * v0, tol);
  // Rolling without slipping: the contact point is at rest, v_x = R w_y (w_y > 0 rolls to +x).
  EXPECT_NEAR(q.vx[0] - p.radius * q.wy[0], 0.0, 4 * tol);
}

TEST_P(Plane, InclineRollsBelowTheFrictionAngleAndSlipsAbove) {
  const double mu = 0.5;
  // A sphere rolls without slipping while tan(theta) < 7 mu / 2 (theta_c = 60.3 deg for mu = 0.5).
  const struct {
    double theta, acceleration;
  } cases[] = {
      {30.0, 5.0 / 7.0 * g * std::sin(30.0 * std::numbers::pi / 180)},
      {70.0, g * (std::sin(70.0 * std::numbers::pi / 180) - mu * std::cos(70.0 * std::numbers::pi / 180))},
  };
  for (const auto& c : cases) {
    PlaneSetup p = grain_on_plane(GetParam(), mu, c.theta * std::numbers::pi / 180);
    const std::int64_t steps = 2000;
    for (std::int64_t s = 0; s < steps; ++s) p.engine.step();
    const double a = p.engine.particles().vx[0] / (steps * p.dt);
    // The first steps settle the tangential force (implicit: one step; explicit: chatter of
    // amplitude mu g dt): over 2000 steps that is well below 0.5 %.
    EXPECT_NEAR(a, c.acceleration, 5e-3 * c.acceleration) << "theta " << c.theta;
  }
}

INSTANTIATE_TEST_SUITE_P(BothTangentialModes, Plane, ::testing::Values(Tangential::implicit, Tangential::explicit_));

// The small closed drum of the energy tests: 270 grains.
Scene settled_scene() {
  Scene s;
  s.drum.radius = 0.03;
  s.drum.length = 0.05;
  s.grains.n_small = 240;
  s.grains.n_large = 30;
  return s;
}

// That drum's law without damping or friction.
Scene elastic_scene(double dt_fraction) {
  Scene s = settled_scene();
  s.contact.gamma0 = 0;
  s.contact.gamma_t = 0;
  s.friction = {0, 0, 0, 0, 0, 0, 0};
  s.time.dt_fraction = dt_fraction;
  return s;
}

// That drum with elastic frictionless grains at random velocities.
Engine elastic_drum(double dt_fraction) {
  omp_set_num_threads(1);
  const Scene s = elastic_scene(dt_fraction);
  Engine e(engine_config(s));
  insert_grains(e, s);
  Random rng(11);
  Particles& p = e.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = rng.uniform(-0.3, 0.3);
    p.vy[i] = rng.uniform(-0.3, 0.3);
    p.vz[i] = rng.uniform(-0.3, 0.3);
  }
  return e;
}

// Potential energy measured from the drum's bottom, so that the total is positive.
double total_energy(const Engine& e) {
  const Particles& p = e.particles();
  double lift = 0;
  for (std::size_t i = 0; i < p.size(); ++i) lift += g * e.config().drum_radius / p.inv_mass[i];
  return e.energy().total() + lift;
}


TEST(Energy, ElasticFrictionlessGrainsConserveEnergy) {
  // Drift = mean energy over the last tenth of 1e5 steps minus that over the first tenth, so
  // that Verlet's bounded O(dt^2) fluctuation does not count. The linear spring switches on
  // with a kink at delta = 0, which breaks the shadow Hamiltonian a little at every contact
  // onset. Measured in this dense 270-grain drum over 1e5 steps (|drift|, max deviation):
  // t_c/30: 1.5e-4-5e-4, 3e-4-5.6e-4; t_c/40: 3.5e-5-1.5e-4, 1.8e-4-2e-4; t_c/60: 5e-7-1.3e-5,
  // 8-9e-5, for initial speeds 0.1 and 0.3 m/s. The paper's t_c/30 does not hold 1e-4 in a bed
  // this dense; t_c/60 holds it with a margin of 7 (docs/physics.md).
  Engine e = elastic_drum(1.0 / 60.0);
  const std::int64_t steps = 100000, window = steps / 10;
  const double e0 = total_energy(e);
  double first = 0, last = 0;
  for (std::int64_t s = 0; s < steps; ++s) {
    e.step();
    if (s < window) first += total_energy(e);
    if (s >= steps - window) last += total_energy(e);
  }
  EXPECT_LT(std::abs(last - first) / window / e0, 1e-4);
}

// A bed settled with the paper's law, then made elastic and frictionless with the same grains
// in the same places, its grains nudged at 1 mm/s: contacts stay mostly closed, so the
// dynamics is a smooth spring network rather than a chaotic gas.
Engine elastic_bed(const Engine& settled, double dt_fraction, std::uint64_t nudge) {
  Engine e(engine_config(elastic_scene(dt_fraction)));
  Particles p = settled.particles();
  Random rng(nudge);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = rng.uniform(-1e-3, 1e-3);
    p.vy[i] = rng.uniform(-1e-3, 1e-3);
    p.vz[i] = rng.uniform(-1e-3, 1e-3);
    p.wx[i] = p.wy[i] = p.wz[i] = 0;
  }
  e.restore(std::move(p), settled.reference_x(), settled.reference_y(), settled.reference_z(), 0);
  e.compute_forces();
  return e;
}

TEST(Energy, ErrorConvergesAtSecondOrder) {
  // Largest |E - E0| over 0.05 s, relative to the bed's initial kinetic plus elastic energy, at
  // dt = t_c/10, /20, /40, /80: velocity Verlet's error is O(dt^2). A chaotic gas gives no
  // clean order (one trajectory's excursions depend on rare events; measured pair ratios 1.7
  // to 10), the settled bed does, but the largest excursion of one nudge is still a noisy
  // statistic: single-nudge slopes measured 1.55, 2.1 and 2.0 (nudges 5, 6, 7) on one settled
  // bed, 1.97 and 1.85 on another. The slope of the mean log error over the three nudges
  // (1.90 on the first bed) is the estimate; [1.6, 2.4] excludes first and third order.
  omp_set_num_threads(1);
  const Scene s = settled_scene();
  Engine settled(engine_config(s));
  insert_grains(settled, s);
  settle(settled, s);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double fractions[] = {1.0 / 10, 1.0 / 20, 1.0 / 40, 1.0 / 80};
  const std::uint64_t nudges[] = {5, 6, 7};
  for (double f : fractions) {
    double log_error = 0, dt = 0;
    for (const std::uint64_t nudge : nudges) {
      Engine e = elastic_bed(settled, f, nudge);
      const double e0 = total_energy(e);
      const Energy start = e.energy();
      const double scale = start.translational + start.rotational + start.elastic;
      double worst = 0;
      for (std::int64_t k = 0, n = std::llround(0.05 / e.dt()); k < n; ++k) {
        e.step();
        worst = std::max(worst, std::abs(total_energy(e) - e0));
      }
      log_error += std::log(worst / scale) / std::size(nudges);
      dt = e.dt();
    }
    const double x = std::log(dt), y = log_error;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double n = 4;
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  EXPECT_GT(slope, 1.6);
  EXPECT_LT(slope, 2.4);
}

}  // namespace

TEST(Engine, RefusesARingThatIsNoPowerOfTwoAndANegativeMeasureAhead) {
  // The ring's slot is a grain's index masked by its size less one, and the travel bound grows by
  // measure_ahead of the last step's move: either wrong would break the sums or the rebuilds quietly.
  const auto config = [](std::int32_t ring, double ahead) {
    EngineConfig cfg;
    cfg.drum_radius = 0.05;
    cfg.drum_length = 0.1;
    cfg.ring_slots = ring;
    cfg.measure_ahead = ahead;
    return cfg;
  };
  EXPECT_NO_THROW(Engine(config(0, 2.0)));
  EXPECT_NO_THROW(Engine(config(64, 0.0)));
  for (const std::int32_t ring : {32, 100, 1 << 25})
    EXPECT_THROW(Engine(config(ring, 2.0)), std::invalid_argument) << ring;
  for (const double ahead : {-1.0, std::numeric_limits<double>::quiet_NaN()})
    EXPECT_THROW(Engine(config(4096, ahead)), std::invalid_argument) << ahead;
}
