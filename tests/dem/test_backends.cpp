// The serial reference backend against the CPU backend: bitwise the same states after steps over
// several list rebuilds, on a small drum with caps (the CPU backend's serial path), a periodic drum
// over 1,024 grains that the CPU backend runs on 2 threads, under the spring law and under the
// explicit tangential treatment.
#include "dem/cpu_backend.hpp"
#include "dem/engine.hpp"
#include "dem/fill.hpp"
#include "same_state.hpp"

#include <gtest/gtest.h>

#include <omp.h>

#include <numbers>
#include <random>
#include <string>
#include <vector>

using namespace drumseg::dem;

namespace {

using Kind = EngineConfig::BackendKind;

// A scene's grains, filled, then thrown at up to 1 m/s in a drum spun at 3 rev/s, so that they
// collide and the lists turn over from the first steps.
Engine thrown(const std::string& scene, const std::vector<std::string>& overrides, Kind kind) {
  const Scene s = load_scene(DRUMSEG_SOURCE_DIR "/tests/scenes/" + scene, overrides);
  EngineConfig cfg = engine_config(s);
  cfg.backend = kind;
  Engine e(cfg);
  insert_grains(e, s);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> speed(-1, 1);
  Particles& p = e.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = speed(rng);
    p.vy[i] = speed(rng);
    p.vz[i] = speed(rng);
  }
  e.set_omega(2 * std::numbers::pi * 3.0);
  e.compute_forces();
  return e;
}

// The grains bit for bit, and the contact statistics.
void expect_same(const Engine& a, const Engine& b) {
  expect_same_state(a, b);
  EXPECT_EQ(a.contact_stats().contacts, b.contact_stats().contacts);
  EXPECT_EQ(a.contact_stats().max_overlap, b.contact_stats().max_overlap);
}

// `steps` steps of each backend from the same scene, in two calls, over at least two list rebuilds.
void expect_same_steps(const std::string& scene, const std::vector<std::string>& overrides, int threads,
                       int steps) {
  omp_set_num_threads(threads);
  Engine fast = thrown(scene, overrides, Kind::cpu);
  Engine serial = thrown(scene, overrides, Kind::serial);
  ASSERT_STREQ(fast.backend().name(), "cpu");
  ASSERT_STREQ(serial.backend().name(), "serial");
  expect_same(fast, serial);
  const std::int64_t built = fast.rebuild_count();
  for (int half = 0; half < 2; ++half) {
    EXPECT_EQ(fast.advance(steps / 2).steps, steps / 2);
    EXPECT_EQ(serial.advance(steps / 2).steps, steps / 2);
    expect_same(fast, serial);
  }
  EXPECT_GE(fast.rebuild_count() - built, 2) << "the steps must cross two list rebuilds";
  EXPECT_EQ(fast.rebuild_count(), serial.rebuild_count());
  omp_set_num_threads(1);
}

TEST(SerialBackend, StepsBitwiseAsTheCpuBackendInASmallDrumWithCaps) {
  expect_same_steps("tiny.toml", {}, 2, 400);
}

TEST(SerialBackend, StepsBitwiseAsTheCpuBackendOnTwoThreadsInAPeriodicDrum) {
  omp_set_num_threads(2);
  const Engine probe = thrown("threads.toml", {"drum.axis=periodic"}, Kind::cpu);
  ASSERT_GE(probe.particles().size(), 1024u);
  ASSERT_TRUE(dynamic_cast<const CpuBackend&>(probe.backend()).parallel()) << "the CPU backend must use both threads";
  expect_same_steps("threads.toml", {"drum.axis=periodic"}, 2, 300);
}

TEST(SerialBackend, StepsBitwiseAsTheCpuBackendUnderTheSpringLaw) {
  expect_same_steps("tiny.toml", {"contact.tangential=spring"}, 1, 400);
}

TEST(SerialBackend, StepsBitwiseAsTheCpuBackendUnderTheExplicitTreatmentWithCapsAtRest) {
  expect_same_steps("tiny.toml", {"contact.tangential=explicit", "drum.caps_rotate=false"}, 2, 400);
}

TEST(SerialBackend, StopsAtTheOverlapLimitAsTheCpuBackend) {
  Engine fast = thrown("tiny.toml", {}, Kind::cpu);
  Engine serial = thrown("tiny.toml", {}, Kind::serial);
  // A limit that the thrown grains pass within the first steps: both stop one step after.
  const double limit = 1e-4;
  const Advanced a = fast.advance(200, limit), b = serial.advance(200, limit);
  ASSERT_LT(a.steps, 200);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.max_overlap, b.max_overlap);
  expect_same(fast, serial);
}

}  // namespace
