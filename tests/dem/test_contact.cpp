// Two-body collisions through the engine's force loop against the damped linear oscillator:
// e = exp(-gamma t_c / 2m), t_c = pi / sqrt(k/m - (gamma/2m)^2), for every pair and mode.
#include "dem/collision.hpp"
#include "dem/contact.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <tuple>

using namespace drumseg::dem;

namespace {

Scene scene_with(Scaling scaling, double dt_fraction = 1.0 / 30.0) {
  Scene s;
  s.contact.scaling = scaling;
  s.time.dt_fraction = dt_fraction;
  return s;
}

// Velocity Verlet's energy error within a contact oscillates with amplitude ~ (w dt)^2 / 8 of
// the kinetic energy and is frozen in at release: a second term, (pi dt/t_c)^2 / 8.
double restitution_tolerance(double e, double dt_over_tc) {
  const double verlet = std::numbers::pi * dt_over_tc;
  return -2 * std::log(e) * dt_over_tc + 0.125 * verlet * verlet;
}

double duration_tolerance(double e, double dt_over_tc) {
  const double verlet = std::numbers::pi * dt_over_tc;
  return -2 * std::log(e) * dt_over_tc + 0.25 * verlet * verlet;
}

class Collision : public ::testing::TestWithParam<std::tuple<Scaling, PairKind>> {};

TEST_P(Collision, MatchesDampedOscillator) {
  const auto [scaling, kind] = GetParam();
  const Scene scene = scene_with(scaling);
  const ContactTable t = make_contact_table(scene);
  const PairSummary& ps = t.summary[static_cast<int>(kind)];
  const CollisionResult r = simulate_collision(scene, kind, 0.2);
  // The dashpot force jumps to gamma v at first touch and from -gamma v at release, in the
  // middle of a step: each jump misplaces up to beta dt of relative momentum (beta = gamma/2m,
  // beta t_c = -ln e), so |e - e_analytic| <= -2 ln(e) dt/t_c + the Verlet term. The duration carries the same
  // O(dt) term plus velocity Verlet's frequency error and the interpolated crossings,
  // O((pi dt/t_c)^2 / 4).
  EXPECT_NEAR(r.restitution, ps.e_analytic, restitution_tolerance(ps.e_analytic, t.dt / ps.t_contact))
      << ps.name << " " << name(scaling);
  EXPECT_NEAR(r.duration, ps.t_contact, duration_tolerance(ps.e_analytic, t.dt / ps.t_contact) * ps.t_contact)
      << ps.name << " " << name(scaling);
}

INSTANTIATE_TEST_SUITE_P(
    AllPairsAllModes, Collision,
    ::testing::Combine(::testing::Values(Scaling::as_printed, Scaling::consistent, Scaling::exact_restitution),
                       ::testing::Values(PairKind::SS, PairKind::SL, PairKind::LL, PairKind::SW, PairKind::LW)));

TEST(ContactTable, ExactRestitutionHitsRequestedValueForEveryPair) {
  Scene s = scene_with(Scaling::exact_restitution);
  s.contact.restitution = 0.8;
  const ContactTable t = make_contact_table(s);
  for (int k = 0; k < 5; ++k) {
    EXPECT_NEAR(t.summary[k].e_analytic, 0.8, 1e-12) << t.summary[k].name;
    const CollisionResult r = simulate_collision(s, static_cast<PairKind>(k), 0.2);
    // The dashpot's onset and release error, as above.
    EXPECT_NEAR(r.restitution, 0.8, restitution_tolerance(0.8, t.dt / t.summary[k].t_contact)) << t.summary[k].name;
  }
}

TEST(ContactTable, ConsistentScalingReproducesTheDesignNumbers) {
  const ContactTable t = make_contact_table(scene_with(Scaling::consistent));
  // Values computed independently (../shared/peers/params.py): k, gamma, t_c, e per pair.
  const double k[5] = {120, 160, 240, 240, 480};
  const double tc[5] = {1.195394962712345e-3, 1.3803553931058452e-3, 2.39078992542469e-3,
                        1.1956458986438767e-3, 2.3912917972877534e-3};
  const double e[5] = {0.9635231230187158, 0.9579992555185405, 0.9635231230187158,
                       0.9283623254122101, 0.9283623254122101};
  for (int p = 0; p < 5; ++p) {
    EXPECT_NEAR(t.summary[p].c.k, k[p], 1e-9);
    EXPECT_NEAR(t.summary[p].t_contact, tc[p], 1e-12);
    EXPECT_NEAR(t.summary[p].e_analytic, e[p], 1e-12);
  }
  EXPECT_NEAR(t.dt, 3.9846498757078163e-05, 1e-15);
}

TEST(ContactTable, AsPrintedScalingSpreadsRestitutionAcrossPairs) {
  // The printed k = k0 R0 / Reff: t_c from 0.36 ms (S-S) to 2.9 ms, e from 0.91 to 0.99.
  const ContactTable t = make_contact_table(scene_with(Scaling::as_printed));
  EXPECT_NEAR(t.summary[0].t_contact, 0.36e-3, 0.01e-3);
  double emin = 1, emax = 0;
  for (const auto& s : t.summary) {
    emin = std::min(emin, s.e_analytic);
    emax = std::max(emax, s.e_analytic);
  }
  EXPECT_NEAR(emin, 0.91, 0.01);
  EXPECT_NEAR(emax, 0.99, 0.01);
}

TEST(ContactTable, ImplicitTangentialIsTheBackwardEulerGain) {
  Scene s;
  s.contact.tangential = Tangential::implicit;
  const ContactTable t = make_contact_table(s);
  const PairSummary& ss = t.summary[0];
  const double m_t = 2.0 / 7.0 * ss.m_eff;
  EXPECT_NEAR(ss.tangential_stiffness, 6.0 * t.dt / m_t, 1e-12);
  EXPECT_GT(ss.tangential_stiffness, 40);  // DESIGN.md: about 50 for two small grains
  EXPECT_NEAR(ss.c.gamma_t, 6.0 / (1 + ss.tangential_stiffness), 1e-12);
  s.contact.tangential = Tangential::explicit_;
  EXPECT_EQ(make_contact_table(s).summary[0].c.gamma_t, 6.0);
}

TEST(ContactForce, DashpotOpposesApproachAndFrictionOpposesSliding) {
  PairCoefficients c{100, 0.01, 0.5, 1.0};
  // i approaches along +x (n = +x) while sliding along +y.
  const ContactForce f = contact_force(c, 1e-4, 1, 0, 0, 0.1, 0.05, 0);
  EXPECT_NEAR(f.fn, 100 * 1e-4 + 0.01 * 0.1, 1e-15);
  EXPECT_LT(f.fx, 0);  // pushed back
  EXPECT_NEAR(f.fy, -std::min(0.5 * f.fn, 1.0 * 0.05), 1e-15);
  EXPECT_NEAR(f.fz, 0, 1e-15);
}

}  // namespace
