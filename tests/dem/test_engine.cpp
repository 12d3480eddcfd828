// The engine against classical mechanics: a sphere sliding then rolling on a rough plane, a
// sphere on an incline below and above its friction angle, energy conservation of elastic
// frictionless grains, and the rotating bed.
#include "dem/engine.hpp"
#include "dem/fill.hpp"
#include "dem/observe.hpp"

#include <gtest/gtest.h>

#include <omp.h>

#include <array>
#include <cmath>
#include <map>
#include <vector>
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

INSTANTIATE_TEST_SUITE_P(TangentialLaws, Plane,
                         ::testing::Values(Tangential::implicit, Tangential::explicit_, Tangential::spring));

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

// The sphere-wall contact's sliding mode: mass m_t = (2/7) m (a wall's m_eff is the grain's mass),
// on the spring law's k_t and gamma_t^s.
struct SlidingMode {
  double m_t, k_t, gamma_t, omega, zeta;
};
SlidingMode sliding_mode(const PlaneSetup& p) {
  const PairCoefficients& c = p.engine.config().table.cap[small];
  const double m_t = 2.0 / 7.0 * p.mass;
  return {m_t, c.k_t, c.gamma_t, std::sqrt(c.k_t / m_t), c.gamma_t / (2 * std::sqrt(c.k_t * m_t))};
}

TEST(Spring, ARollingSpheresContactSticksWhereTheHistoryFreeLawCreeps) {
  // A sphere rolling down a 30 degree incline needs the friction F = (2/7) m g sin(theta), below
  // mu m g cos(theta): the contact point should be at rest. The spring holds F at k_t xi = F with
  // the sliding velocity v_s = v_x - R w_y zero; the history-free law can only make F from
  // gamma_t' v_s, so its contact creeps at v_s = F / gamma_t'.
  const double theta = 30.0 * std::numbers::pi / 180, mu = 0.5;
  const std::int64_t steps = 4000;
  PlaneSetup spring = grain_on_plane(Tangential::spring, mu, theta);
  PlaneSetup paper = grain_on_plane(Tangential::implicit, mu, theta);
  for (std::int64_t s = 0; s < steps; ++s) {
    spring.engine.step();
    paper.engine.step();
  }
  const double drive = 2.0 / 7.0 * spring.mass * g * std::sin(theta);
  const auto slip = [](const PlaneSetup& p) {
    const Particles& q = p.engine.particles();
    return q.vx[0] - p.radius * q.wy[0];
  };
  // The history-free law: the creep is F / gamma_t' to the rounding of the steady state (1e-9).
  const double gamma_applied = paper.engine.config().table.cap[small].gamma_t;
  EXPECT_NEAR(slip(paper), drive / gamma_applied, 1e-9 * drive / gamma_applied);
  // The spring: the contact began at rest with the spring unstretched, so the tangential mode rings
  // with a slip amplitude of at most omega F / k_t, decaying as exp(-zeta omega t) (zeta = 0.034 at
  // the default damping ratio): after 4,000 steps (~65 periods) that bound is 1e-6 of it; the test
  // allows that bound, 4 orders of magnitude below the creep.
  const SlidingMode mode = sliding_mode(spring);
  const double ring = mode.omega * drive / mode.k_t * std::exp(-mode.zeta * mode.omega * steps * spring.dt);
  EXPECT_LT(std::abs(slip(spring)), ring);
  EXPECT_LT(ring, 1e-3 * drive / gamma_applied);
  // The spring balances the drive: k_t |xi| = F (to the ring's share of the force, and the dashpot's).
  const Spring xi = spring.engine.history().walls(0).low;
  EXPECT_NEAR(mode.k_t * std::hypot(xi.x, xi.y, xi.z), drive, 1e-4 * drive);
}

TEST(Spring, AStuckContactOscillatesAtTheTangentialSpringsFrequency) {
  // A sphere at rest on a flat wall, given a small sideways speed v0: its contact point, held by the
  // spring (k_t v0 / omega stays far below mu m g), oscillates as the sliding mode m_t on k_t damped by
  // gamma_t^s: v_s(t) ~ exp(-zeta omega t) cos(omega_d t), omega_d = omega sqrt(1 - zeta^2). The period
  // from the zero crossings of v_s over 10 periods, each located by linear interpolation. Velocity
  // Verlet's phase error at omega dt (~0.1 here) is (omega dt)^2 / 24 ~ 5e-4 of the period; the
  // interpolation's error over the 10 periods is smaller; 2e-3 allows both.
  const double mu = 0.5, v0 = 2e-4;
  PlaneSetup p = grain_on_plane(Tangential::spring, mu, 0.0);
  const SlidingMode mode = sliding_mode(p);
  ASSERT_LT(v0 * std::sqrt(mode.k_t * mode.m_t), 0.1 * mu * p.mass * g);
  Particles& q = p.engine.particles();
  q.vx[0] = v0;
  std::vector<double> crossings;
  double before = v0;
  for (std::int64_t s = 1; crossings.size() < 21; ++s) {
    p.engine.step();
    const double now = q.vx[0] - p.radius * q.wy[0];
    if ((before > 0) != (now > 0)) crossings.push_back((s - 1 + before / (before - now)) * p.dt);
    before = now;
    ASSERT_LT(s, 100000) << "no oscillation";
  }
  const double period = (crossings[20] - crossings[0]) / 10;
  const double expected = 2 * std::numbers::pi / (mode.omega * std::sqrt(1 - mode.zeta * mode.zeta));
  EXPECT_NEAR(period, expected, 2e-3 * expected);
}

// A spring drum: settled_scene's 270 grains under the spring law, poured and run for `steps`.
Engine spring_drum(std::int64_t steps) {
  omp_set_num_threads(1);
  Scene s = settled_scene();
  s.contact.tangential = Tangential::spring;
  Engine e(engine_config(s));
  insert_grains(e, s);
  e.advance(steps);
  return e;
}

// The live pair springs by (owner id, partner id).
std::map<std::pair<std::int64_t, std::int64_t>, std::array<double, 3>> springs_by_id(const Engine& e) {
  std::map<std::pair<std::int64_t, std::int64_t>, std::array<double, 3>> out;
  for (const ContactHistory::Row& r : e.history().rows(e.step_count()))
    out[{e.particles().id[static_cast<std::size_t>(r.owner)], r.partner}] = {r.xi.x, r.xi.y, r.xi.z};
  return out;
}

TEST(Spring, TheSpringsFollowTheGrainsThroughAListRebuild) {
  // A rebuild re-sorts the grains by cell: each spring must stay with its two grains (by id), bitwise.
  Engine e = spring_drum(3000);
  const auto before = springs_by_id(e);
  const std::vector<std::int64_t> order = e.particles().id;
  std::vector<std::array<double, 3>> walls;
  for (std::size_t g = 0; g < order.size(); ++g) {
    const ContactHistory::WallSprings& w = e.history().walls(g);
    walls.push_back({w.cylinder.x, w.cylinder.y, w.low.z});
  }
  e.rebuild();
  ASSERT_NE(e.particles().id, order) << "the rebuild did not reorder the grains: no test of the history's sort";
  ASSERT_GT(before.size(), 100u);
  EXPECT_EQ(springs_by_id(e), before);
  std::map<std::int64_t, std::array<double, 3>> walls_by_id;
  for (std::size_t g = 0; g < order.size(); ++g) walls_by_id[order[g]] = walls[g];
  for (std::size_t g = 0; g < order.size(); ++g) {
    const ContactHistory::WallSprings& w = e.history().walls(g);
    EXPECT_EQ(walls_by_id[e.particles().id[g]], (std::array<double, 3>{w.cylinder.x, w.cylinder.y, w.low.z})) << g;
  }
}

TEST(Spring, ARestoredStateWithItsHistoryGoesOnBitwise) {
  // A state taken as a checkpoint takes it (the particles, the build's positions, the live springs as
  // rows and the wall springs) and restored in a new engine runs on bitwise as the first one; the same
  // restore with the history dropped does not.
  Engine a = spring_drum(2000);
  const auto copy = [&](bool with_history) {
    Engine b(a.config());
    ContactHistory h;
    std::vector<ContactHistory::WallSprings> walls(a.particles().size());
    if (with_history)
      for (std::size_t g = 0; g < walls.size(); ++g) walls[g] = a.history().walls(g);
    const std::size_t n = walls.size();
    h.assign(n, with_history ? a.history().rows(a.step_count()) : std::vector<ContactHistory::Row>{},
             std::move(walls));
    b.set_history(std::move(h));
    EXPECT_TRUE(b.restore(a.particles(), a.reference_x(), a.reference_y(), a.reference_z(), a.step_count()));
    return b;
  };
  Engine b = copy(true), c = copy(false);
  a.advance(500);
  b.advance(500);
  c.advance(500);
  EXPECT_EQ(a.particles().x, b.particles().x);
  EXPECT_EQ(a.particles().vy, b.particles().vy);
  EXPECT_EQ(a.particles().wz, b.particles().wz);
  EXPECT_NE(a.particles().vy, c.particles().vy);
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
