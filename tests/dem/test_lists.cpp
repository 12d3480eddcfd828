// The engine's lists against no lists at all: at every step of a poured, fast-spun drum, the
// forces and torques on every grain and the number of contacts equal a sum over all pairs and
// every wall, written here from the contact law alone. A pair missing from the neighbour list
// or the near list, or a grain missing from the wall candidates, shows as a wrong count.
#include "dem/cpu_backend.hpp"
#include "dem/engine.hpp"
#include "dem/fill.hpp"
#include "same_state.hpp"

#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

using namespace drumseg::dem;

namespace {

// The CPU backend behind a facade, for what is its own (its order, threads and rings).
const CpuBackend& cpu(const Engine& e) { return dynamic_cast<const CpuBackend&>(e.backend()); }

struct Reference {
  std::vector<double> fx, fy, fz, tx, ty, tz;
  std::int64_t contacts = 0;
};

struct Body {
  double x, y, z, vx, vy, vz, wx, wy, wz, r;
};

// The force and torque on grain a from a contact of normal n (from a towards the other body);
// `other_v` is the velocity of the other body's surface at the contact.
void add_contact(Reference& out, std::size_t a, const Body& g, const PairCoefficients& c, double delta, Vec3 n,
                 Vec3 other_v, double torque_radius_other, std::size_t b, bool pair) {
  const Vec3 own{g.vx + g.r * (g.wy * n.z - g.wz * n.y), g.vy + g.r * (g.wz * n.x - g.wx * n.z),
                 g.vz + g.r * (g.wx * n.y - g.wy * n.x)};
  const ContactForce f =
      contact_force(c, delta, n.x, n.y, n.z, own.x - other_v.x, own.y - other_v.y, own.z - other_v.z);
  out.fx[a] += f.fx;
  out.fy[a] += f.fy;
  out.fz[a] += f.fz;
  out.tx[a] += g.r * f.tx;
  out.ty[a] += g.r * f.ty;
  out.tz[a] += g.r * f.tz;
  if (pair) {
    out.fx[b] -= f.fx;
    out.fy[b] -= f.fy;
    out.fz[b] -= f.fz;
    out.tx[b] += torque_radius_other * f.tx;
    out.ty[b] += torque_radius_other * f.ty;
    out.tz[b] += torque_radius_other * f.tz;
  }
  ++out.contacts;
}

// Forces at the state a step ended in: its velocities less the closing half kick are those the
// forces were computed with.
Reference all_pairs(const Engine& e) {
  const Particles& p = e.particles();
  const EngineConfig& cfg = e.config();
  const std::size_t n = p.size();
  const double h = 0.5 * e.dt(), l = cfg.drum_length, om = e.omega(), cap_om = cfg.caps_rotate ? om : 0.0;
  std::vector<Body> b(n);
  for (std::size_t i = 0; i < n; ++i)
    b[i] = {p.x[i],
            p.y[i],
            p.z[i],
            p.vx[i] - h * p.inv_mass[i] * p.fx[i],
            p.vy[i] - h * p.inv_mass[i] * p.fy[i],
            p.vz[i] - h * p.inv_mass[i] * p.fz[i],
            p.wx[i] - h * p.inv_inertia[i] * p.tx[i],
            p.wy[i] - h * p.inv_inertia[i] * p.ty[i],
            p.wz[i] - h * p.inv_inertia[i] * p.tz[i],
            p.radius[i]};
  Reference out;
  for (auto* v : {&out.fx, &out.fy, &out.fz, &out.tx, &out.ty, &out.tz}) v->assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double m = 1.0 / p.inv_mass[i];
    out.fx[i] += m * cfg.gravity.x;
    out.fy[i] += m * cfg.gravity.y;
    out.fz[i] += m * cfg.gravity.z;
    for (std::size_t j = i + 1; j < n; ++j) {
      double dz = b[j].z - b[i].z;
      if (cfg.periodic) dz -= l * std::round(dz / l);
      const double dx = b[j].x - b[i].x, dy = b[j].y - b[i].y, d = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double delta = b[i].r + b[j].r - d;
      if (delta <= 0) continue;
      const Vec3 nrm{dx / d, dy / d, dz / d};
      // j's surface at the contact: v_j + w_j x (-R_j n).
      const Vec3 other{b[j].vx - b[j].r * (b[j].wy * nrm.z - b[j].wz * nrm.y),
                       b[j].vy - b[j].r * (b[j].wz * nrm.x - b[j].wx * nrm.z),
                       b[j].vz - b[j].r * (b[j].wx * nrm.y - b[j].wy * nrm.x)};
      add_contact(out, i, b[i], cfg.table.pair[p.species[i]][p.species[j]], delta, nrm, other, b[j].r, j, true);
    }
    const unsigned char s = p.species[i];
    const double rho = std::hypot(b[i].x, b[i].y);
    if (rho + b[i].r > cfg.drum_radius) {
      const Vec3 nrm{b[i].x / rho, b[i].y / rho, 0};
      // The cylinder's surface turns at omega about z.
      add_contact(out, i, b[i], cfg.table.cylinder[s], rho + b[i].r - cfg.drum_radius, nrm,
                  {-om * cfg.drum_radius * nrm.y, om * cfg.drum_radius * nrm.x, 0}, 0, i, false);
    }
    if (!cfg.periodic) {
      const Vec3 cap_v{-cap_om * b[i].y, cap_om * b[i].x, 0};
      if (b[i].r - b[i].z > 0) add_contact(out, i, b[i], cfg.table.cap[s], b[i].r - b[i].z, {0, 0, -1}, cap_v, 0, i, false);
      if (b[i].z + b[i].r - l > 0)
        add_contact(out, i, b[i], cfg.table.cap[s], b[i].z + b[i].r - l, {0, 0, 1}, cap_v, 0, i, false);
    }
  }
  return out;
}

using Order = EngineConfig::GridOrder;

class Lists : public ::testing::TestWithParam<std::tuple<Axis, Order>> {};

TEST_P(Lists, ForcesAndContactsEqualTheAllPairsSumAtEveryStep) {
  // The grains are poured from a loose layer into a drum spun at 3 rev/s: they fall, hit the
  // bed at up to ~0.7 m/s and are thrown along the wall, so the lists are rebuilt and the near
  // list refreshed often. Tolerance: the two sums add the same terms in other orders, and the
  // velocities are recovered from the half kick, both ~1e-16 of forces below 0.1 N; a missed
  // contact is off by k delta, with delta of order v dt ~ 1e-5 m here (~1e-3 N).
  Scene s = load_scene(DRUMSEG_SOURCE_DIR "/tests/scenes/tiny.toml", {});
  s.drum.axis = std::get<0>(GetParam());
  s.drum.rotation_rate = 3.0;
  EngineConfig cfg = engine_config(s);
  cfg.order = std::get<1>(GetParam());
  Engine e(cfg);
  ASSERT_EQ(cpu(e).transverse(), cfg.order == Order::transverse);
  insert_grains(e, s);
  e.set_omega(2 * std::numbers::pi * s.drum.rotation_rate);
  e.compute_forces();
  const int steps = 3000;
  for (int step = 0; step < steps; ++step) {
    e.step();
    const Reference ref = all_pairs(e);
    const Particles& p = e.particles();
    ASSERT_EQ(e.contact_stats().contacts, ref.contacts) << "step " << step;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double got[6] = {p.fx[i], p.fy[i], p.fz[i], p.tx[i], p.ty[i], p.tz[i]};
      const double want[6] = {ref.fx[i], ref.fy[i], ref.fz[i], ref.tx[i], ref.ty[i], ref.tz[i]};
      for (int c = 0; c < 6; ++c) ASSERT_NEAR(got[c], want[c], 1e-12) << "step " << step << " grain " << i;
    }
  }
  // The scene did what it is for: many list builds, and grains at the walls and in contact.
  EXPECT_GT(e.rebuild_count(), 30);
  EXPECT_GT(e.contact_stats().contacts, static_cast<std::int64_t>(e.particles().size()) / 2);
}

INSTANTIATE_TEST_SUITE_P(Axes, Lists,
                         ::testing::Combine(::testing::Values(Axis::caps, Axis::periodic),
                                            ::testing::Values(Order::axial, Order::transverse)),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param) == Axis::caps ? "caps" : "periodic") +
                                  (std::get<1>(info.param) == Order::axial ? "_axial" : "_transverse");
                         });

// The engine's settings that no scene sets.
struct Knobs {
  std::int32_t ring_slots = EngineConfig{}.ring_slots;
  double measure_ahead = EngineConfig{}.measure_ahead;
  Order order = Order::automatic;
};

// 2,520 grains (above the engine's threshold for threads) in a drum spun at 3 rev/s: rebuilds,
// near-list refreshes and wall contacts every few steps.
Engine poured_fast_drum(bool periodic = false, const std::vector<std::string>& overrides = {}, Knobs knobs = {}) {
  Scene s = load_scene(DRUMSEG_SOURCE_DIR "/tests/scenes/threads.toml", overrides);
  if (periodic) s.drum.axis = Axis::periodic;
  s.drum.rotation_rate = 3.0;
  EngineConfig cfg = engine_config(s);
  cfg.ring_slots = knobs.ring_slots;
  cfg.measure_ahead = knobs.measure_ahead;
  cfg.order = knobs.order;
  Engine e(cfg);
  insert_grains(e, s);
  // Thrown at up to 1 m/s, so that they collide and the lists turn over from the first steps.
  Random rng(3);
  Particles& p = e.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = rng.uniform(-1, 1);
    p.vy[i] = rng.uniform(-1, 1);
    p.vz[i] = rng.uniform(-1, 1);
  }
  e.set_omega(2 * std::numbers::pi * s.drum.rotation_rate);
  e.compute_forces();
  return e;
}

// The number of pairs closer than the skin to touching, by a plain double loop in the list search's
// own arithmetic ((r_i + skin) + r_j against the distance squared), so that a pair at the bound
// counts the same in both.
std::size_t pairs_within_skin(const Engine& e) {
  const Particles& p = e.particles();
  const EngineConfig& cfg = e.config();
  std::size_t count = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i];
      double dz = p.z[j] - p.z[i];
      if (cfg.periodic) dz = kernel::axial_image(dz, cfg.drum_length);
      const double reach = p.radius[i] + cfg.skin + p.radius[j];
      count += dx * dx + dy * dy + dz * dz < reach * reach;
    }
  return count;
}

TEST(List, HoldsEveryPairWithinTheSkinOnce) {
  // Grains thrown about a drum spun fast, with and without caps, sorted in either order (in the
  // transverse one with a periodic axis, the rows wrap): at each of a few builds the list has as
  // many pairs as the double loop finds (a pair missed and none doubled, or both equally often,
  // which a build of hundreds of pairs at random places does not do). One thread, so that the part
  // boundaries of the build do not hide a pair either way.
  omp_set_num_threads(1);
  for (const bool periodic : {false, true})
    for (const Order order : {Order::axial, Order::transverse}) {
      Engine e = poured_fast_drum(periodic, {}, {.order = order});
      for (int build = 0; build < 4; ++build) {
        for (int k = 0; k < 60; ++k) e.step();
        e.rebuild();
        const std::size_t want = pairs_within_skin(e);
        ASSERT_GT(want, e.particles().size());
        EXPECT_EQ(e.pair_count(), want) << (periodic ? "periodic" : "caps") << ", transverse " << cpu(e).transverse()
                                        << ", build " << build;
      }
    }
}

TEST(List, SumsTheSameForcesInEitherOrderInALargeDrum) {
  // A periodic drum 40 cm across and 3 cells long, filled with a simple cubic lattice of small grains
  // (43,000), each pressed into its 6 neighbours, sorted in either order. Transversely, ~16 blocks of
  // ~2,700 grains and ~8,000 touching pairs each run in several chunks, and each layer's last row adds
  // to its first row, before it: a grain closed while a later chunk of its block still adds to it
  // (the sweep's bound not lowered by the block's pairs behind) loses those forces. Tolerance: the two
  // orders add the same terms in other orders (~1e-16 of forces of ~6e-4 N); a lost contact is off by
  // its whole force.
  const double r = 2.4e-3, gap = 2 * r * (1 - 1e-3), radius = 0.2;
  const int planes = 8;
  Scene s = load_scene(DRUMSEG_SOURCE_DIR "/tests/scenes/threads.toml", {});
  s.drum.axis = Axis::periodic;
  s.drum.radius = radius;
  s.drum.length = planes * gap;
  const auto lattice = [&](Order order, int threads) {
    EngineConfig cfg = engine_config(s);
    cfg.order = order;
    Engine e(cfg);
    std::int64_t id = 0;
    const int half = static_cast<int>((radius - r) / gap);
    for (int k = 0; k < planes; ++k)
      for (int a = -half; a <= half; ++a)
        for (int b = -half; b <= half; ++b)
          if (std::hypot(a * gap, b * gap) < radius - 2 * r) e.add(small, a * gap, b * gap, (k + 0.5) * gap, id++);
    omp_set_num_threads(threads);
    e.compute_forces();
    return e;
  };
  const Engine axial = lattice(Order::axial, 1);
  ASSERT_GT(axial.particles().size(), 40000u);
  ASSERT_FALSE(cpu(axial).transverse());
  std::vector<std::size_t> at(axial.particles().size());
  for (std::size_t k = 0; k < at.size(); ++k) at[static_cast<std::size_t>(axial.particles().id[k])] = k;
  for (const int threads : {1, 2}) {
    const Engine e = lattice(Order::transverse, threads);
    ASSERT_TRUE(cpu(e).transverse());
    EXPECT_EQ(e.contact_stats().contacts, axial.contact_stats().contacts);
    const Particles &p = e.particles(), &q = axial.particles();
    for (std::size_t k = 0; k < p.size(); ++k) {
      const std::size_t o = at[static_cast<std::size_t>(p.id[k])];
      const double got[6] = {p.fx[k], p.fy[k], p.fz[k], p.tx[k], p.ty[k], p.tz[k]};
      const double want[6] = {q.fx[o], q.fy[o], q.fz[o], q.tx[o], q.ty[o], q.tz[o]};
      for (int c = 0; c < 6; ++c) ASSERT_NEAR(got[c], want[c], 1e-12) << threads << " threads, grain " << p.id[k];
    }
  }
}

TEST(Restore, SortsAgainAStateOfAnotherOrder) {
  // A checkpoint in this engine's order is restored as it was; one in another order (here
  // reversed, as an engine that sorted otherwise could have written it) is sorted again and goes
  // on from the same grains. Tolerance: the two runs add the same forces in other orders, ~1e-16
  // of each, for 50 steps of a drum whose grains collide at ~1 m/s; a grain lost, doubled or
  // left with another's state is off by its whole displacement.
  omp_set_num_threads(1);
  Engine e = poured_fast_drum();
  for (int k = 0; k < 30; ++k) e.step();
  Engine same(e.config());
  EXPECT_TRUE(same.restore(e.particles(), e.reference_x(), e.reference_y(), e.reference_z(), e.step_count()));
  Particles p = e.particles();
  const std::size_t n = p.size();
  Particles q = p;
  std::vector<double> rx(n), ry(n), rz(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t from = n - 1 - k;
    for (auto a : {&Particles::x, &Particles::y, &Particles::z, &Particles::vx, &Particles::vy, &Particles::vz,
                   &Particles::wx, &Particles::wy, &Particles::wz, &Particles::fx, &Particles::fy, &Particles::fz,
                   &Particles::tx, &Particles::ty, &Particles::tz, &Particles::radius, &Particles::inv_mass,
                   &Particles::inv_inertia})
      (q.*a)[k] = (p.*a)[from];
    q.species[k] = p.species[from];
    q.id[k] = p.id[from];
    q.label[k] = p.label[from];
    rx[k] = e.reference_x()[from];
    ry[k] = e.reference_y()[from];
    rz[k] = e.reference_z()[from];
  }
  Engine other(e.config());
  other.set_omega(e.omega());
  ASSERT_FALSE(other.restore(q, rx, ry, rz, e.step_count()));
  EXPECT_EQ(other.step_count(), e.step_count());
  for (int k = 0; k < 50; ++k) {
    e.step();
    other.step();
  }
  std::vector<std::size_t> at(n);
  for (std::size_t k = 0; k < n; ++k) at[static_cast<std::size_t>(other.particles().id[k])] = k;
  double worst = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t o = at[static_cast<std::size_t>(e.particles().id[k])];
    worst = std::max({worst, std::abs(e.particles().x[k] - other.particles().x[o]),
                      std::abs(e.particles().y[k] - other.particles().y[o]),
                      std::abs(e.particles().z[k] - other.particles().z[o])});
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(Advance, IsBitwiseAsManySingleStepsOnAnyThreads) {
  // advance() fuses each step's closing half kick with the next one's opening half kick and
  // drift, and keeps the near walls per thread: neither may change a bit, also when the number
  // of threads changes between two calls.
  omp_set_num_threads(1);
  Engine one = poured_fast_drum();
  Engine fused = one;
  for (int k = 0; k < 400; ++k) one.step();
  omp_set_num_threads(2);
  EXPECT_EQ(fused.advance(150).steps, 150);
  omp_set_num_threads(1);
  EXPECT_EQ(fused.advance(250).steps, 250);
  expect_same_state(one, fused);
  EXPECT_GT(one.rebuild_count(), 10);
}

TEST(Advance, RebuildsWhereSingleStepsDoWhateverTheDisplacementsItMeasures) {
  // A single step measures every grain's displacement from the list build's positions; advance()
  // measures only where its travel bound might reach the rebuild's, and with no allowance ahead
  // (measure_ahead 0) each list's crossing step is measured in a pass of its own, after it. A rebuild
  // taken late or early changes the grains' order, and so the state.
  for (const double ahead : {0.0, 2.0})
    for (const int threads : {1, 2}) {
      omp_set_num_threads(1);
      Engine one = poured_fast_drum(false, {}, {.measure_ahead = ahead});
      Engine run = one;
      for (int k = 0; k < 300; ++k) one.step();
      omp_set_num_threads(threads);
      EXPECT_EQ(run.advance(300).steps, 300);
      expect_same_state(one, run);
      EXPECT_GT(one.rebuild_count(), 10);
      EXPECT_EQ(one.rebuild_count(), run.rebuild_count());
    }
}

TEST(Advance, IsBitwiseAsSingleStepsOnOneThreadInShortAndPeriodicDrums) {
  // A periodic drum's block of wrapping pairs reads the first cell layer, which waits for the
  // barrier, and its own last layer is closed right after it; in a 5-layer drum 43 % of the grains
  // are left for after the barrier. Sorted transversely, the threads meet at a plane through the
  // axis and each layer's rows wrap (pairs whose j precede their i). A grain closed before a block
  // added to it, or read before another thread closed it, or a block's slot of another thread's
  // grain left unzeroed after the step (by its owner in the transverse order, by the reader in the
  // periodic axial one), changes the state: 2 threads' advance() must equal 1 thread's steps.
  const std::vector<std::string> short_drum = {"drum.length=0.06", "grains.n_small=1120", "grains.n_large=140"};
  struct Drum {
    bool periodic;
    std::vector<std::string> overrides;
    Order order;
    bool transverse;  // the order it must get
  };
  const Drum drums[] = {
      {true, {}, Order::automatic, false},               // 12 layers
      {true, short_drum, Order::axial, false},           // 5 layers, 1,260 grains
      {true, short_drum, Order::automatic, true},        // 8 layers across
      {false, short_drum, Order::transverse, true}};     // with caps
  for (const Drum& d : drums) {
    omp_set_num_threads(1);
    Engine one = poured_fast_drum(d.periodic, d.overrides, {.order = d.order});
    Engine two = one;
    ASSERT_TRUE(cpu(one).parallel()) << "the drum must run on both threads";
    ASSERT_EQ(cpu(one).transverse(), d.transverse);
    for (int k = 0; k < 300; ++k) one.step();
    omp_set_num_threads(2);
    EXPECT_EQ(two.advance(300).steps, 300);
    expect_same_state(one, two);
    EXPECT_GT(one.rebuild_count(), 5);
  }
}

TEST(Advance, IsBitwiseWithRingBuffersAsWithout) {
  // A long, thin drum (~40 grains a cell layer, 16 blocks of ~600) with rings of 256 slots, against
  // buffers as long as the blocks' windows, on 1, 2 and 3 threads, and then on 2 after 3 (the rings
  // of the thread count before must be left zero): a grain's slot reused before it was closed, or a
  // slot left unzeroed, changes the state.
  const std::vector<std::string> thin = {"drum.radius=0.016", "drum.length=4.0", "grains.n_small=7200",
                                         "grains.n_large=900"};
  for (const bool periodic : {false, true})
    for (const int threads : {1, 2, 3}) {
      omp_set_num_threads(threads);
      Engine windows = poured_fast_drum(periodic, thin, {.ring_slots = 0});
      Engine rings = poured_fast_drum(periodic, thin, {.ring_slots = 256});
      EXPECT_EQ(windows.advance(150).steps, 150);
      EXPECT_EQ(rings.advance(150).steps, 150);
      EXPECT_EQ(cpu(windows).ring_blocks(), 0);
      EXPECT_GE(cpu(rings).ring_blocks(), threads == 1 ? 10 : 6) << threads << " threads, periodic " << periodic;
      if (threads == 3) {
        omp_set_num_threads(2);
        EXPECT_EQ(windows.advance(100).steps, 100);
        EXPECT_EQ(rings.advance(100).steps, 100);
      }
      expect_same_state(windows, rings);
      EXPECT_GT(rings.rebuild_count(), 3);
    }
}

TEST(Advance, StopsOneStepAfterTheFirstStepAboveTheOverlapLimit) {
  omp_set_num_threads(1);
  Engine stepped = poured_fast_drum();
  Engine fused = stepped;
  // The limit: just below the largest overlap of the first 100 of 200 single steps, so that
  // the stop falls inside them.
  std::vector<double> overlaps;
  Engine probe = stepped;
  for (int k = 0; k < 200; ++k) {
    probe.step();
    overlaps.push_back(probe.contact_stats().max_overlap);
  }
  const double limit = *std::max_element(overlaps.begin(), overlaps.begin() + 100) * (1 - 1e-12);
  ASSERT_GT(limit, 0);
  // Steps are counted from 1: the first above the limit, then the one that has begun with it.
  const std::int64_t above =
      std::find_if(overlaps.begin(), overlaps.end(), [&](double o) { return o > limit; }) - overlaps.begin() + 1;
  const Engine::Advanced a = fused.advance(200, limit);
  EXPECT_EQ(a.steps, above + 1);
  EXPECT_EQ(a.max_overlap, *std::max_element(overlaps.begin(), overlaps.begin() + a.steps));
  for (std::int64_t k = 0; k <= above; ++k) stepped.step();
  expect_same_state(stepped, fused);
}

}  // namespace
