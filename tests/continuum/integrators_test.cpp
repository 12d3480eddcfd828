// The integrators against each other, the explicit stability limit, sensitivities against
// finite differences, and SUNDIALS failures reported with SUNDIALS' own reason.
#include "helpers.hpp"

#include "continuum/model_file.hpp"

#include <gtest/gtest.h>

namespace drumseg::continuum::test {

namespace {

std::vector<double> random_state(const Model& m, double mean, double noise) {
  ModelFile file;
  file.grid = m.grid();
  file.initial.mean = mean;
  file.initial.noise = noise;
  return initial_state(file, m);
}

double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

class IntegratorsAgree : public ::testing::TestWithParam<std::string> {};

TEST_P(IntegratorsAgree, WhereTheExplicitStepIsStable) {
  const std::map<std::string, std::map<std::string, double>> parameters = {
      {"cahn_hilliard", {{"eta", 0.3}}},
      {"aranson_tsimring", {{"eta", 0.3}, {"alpha", 3}, {"gamma", 0.05}, {"nu", 0.05}, {"theta0", 1.9}}},
      {"core_mediated", {{"eta", 0.3}, {"chi", 0.6}, {"core_lifetime", 15}}}};
  auto m = make(GetParam(), {32, 16.0}, parameters.at(GetParam()));
  const std::vector<double> y0 = random_state(*m, 0.1, 0.2);
  SolverSettings s;
  s.rtol = 1e-10;
  s.atol = 1e-12;
  const std::vector<double> times = {10.0, 20.0};
  const auto cvode = solve(*m, y0, 0.0, times, s).y.back();
  s.method = Method::arkode;
  const auto arkode = solve(*m, y0, 0.0, times, s).y.back();
  s.method = Method::explicit_rk4;
  s.dt = 0.5 * explicit_step_limit(*m, 0.0, y0);
  const auto rk4 = solve(*m, y0, 0.0, times, s).y.back();
  s.dt /= 2;
  const auto rk4_half = solve(*m, y0, 0.0, times, s).y.back();
  // CVODE and ARKODE keep their local errors near rtol |y| ~ 1e-10; over a few hundred steps of a
  // bounded, dissipative flow their difference stays below 1e-8.
  EXPECT_LT(max_difference(cvode, arkode), 1e-8);
  // RK4 converges to them at fourth order (16x per halving; 12x leaves room for the
  // pre-asymptotic range), and at a quarter of its limit it agrees to 1e-7.
  const double e1 = max_difference(cvode, rk4), e2 = max_difference(cvode, rk4_half);
  EXPECT_GT(e1 / e2, 12.0) << e1 << " " << e2;
  EXPECT_LT(e2, 1e-7);
}

INSTANTIATE_TEST_SUITE_P(Models, IntegratorsAgree,
                         ::testing::Values("cahn_hilliard", "aranson_tsimring", "core_mediated"));

TEST(ExplicitLimit, GershgorinBoundIsTheCahnHilliardSpectralRadius) {
  const double d0 = 0.5, xi = 1.2;
  const Grid grid{40, 20.0};
  auto m = make("cahn_hilliard", grid, {{"D0", d0}, {"xi", xi}});
  const double dz = grid.dz();
  // At u = 0 the largest |eigenvalue| is that of the shortest wave k~^2 = 4/dz^2:
  // D0 k~^2 (xi^2 k~^2 - 1); RK4 is stable to dt |lambda| = 2.785.
  const double rho = d0 * (4 / (dz * dz)) * (xi * xi * 4 / (dz * dz) - 1);
  EXPECT_NEAR(explicit_stability_limit(*m, 0.0, random_state(*m, 0.0, 1e-4)), 2.785 / rho, 1e-3 * 2.785 / rho);
  // The step the integrator allows is set by the plateaux, where f'' = 3 u^2 - 1 is largest.
  const double fpp = 3 * kPlateauProbe * kPlateauProbe - 1;
  const double rho_plateau = d0 * (4 / (dz * dz)) * (xi * xi * 4 / (dz * dz) + fpp);
  EXPECT_NEAR(explicit_step_limit(*m, 0.0, random_state(*m, 0.0, 1e-4)), 2.785 / rho_plateau,
              1e-9 * 2.785 / rho_plateau);
}

TEST(ExplicitLimit, StepBelowTheLimitStaysBoundedAndAboveItBlowsUpAndIsDetected) {
  auto m = make("cahn_hilliard", {32, 16.0}, {});
  const std::vector<double> y0 = random_state(*m, 0.0, 1e-3);
  const double limit = explicit_step_limit(*m, 0.0, y0);
  SolverSettings s;
  s.method = Method::explicit_rk4;
  s.dt = 0.95 * limit;
  const auto stable = solve(*m, y0, 0.0, {3000 * limit}, s);
  for (double v : stable.y.back()) EXPECT_LT(std::abs(v), 1.5);  // bands saturate at |u| ~ 1
  // Near u = 0 the Gershgorin bound is the spectral radius itself, so 5 % above it the shortest
  // wave grows by |R| > 1 per step from the first step on.
  s.dt = 1.05 * explicit_stability_limit(*m, 0.0, y0);
  s.allow_unstable = true;
  EXPECT_THROW(
      {
        try {
          solve(*m, y0, 0.0, {3000 * limit}, s);
        } catch (const SolveError& e) {
          EXPECT_EQ(e.exit_code(), exit_failed);
          EXPECT_NE(std::string(e.what()).find("blew up"), std::string::npos) << e.what();
          throw;
        }
      },
      SolveError);
  s.allow_unstable = false;
  s.dt = 1.05 * limit;
  try {
    solve(*m, y0, 0.0, {1.0}, s);
    FAIL() << "a step above the limit was not refused";
  } catch (const SolveError& e) {
    EXPECT_EQ(e.exit_code(), exit_refused);
    EXPECT_NE(std::string(e.what()).find("stability limit"), std::string::npos) << e.what();
  }
}

TEST(SundialsFailure, ReportsTheReasonAndTheTimeReached) {
  auto m = make("cahn_hilliard", {64, 32.0}, {});
  const std::vector<double> y0 = random_state(*m, 0.0, 0.1);
  SolverSettings s;
  s.max_steps = 5;
  for (auto [method, flag] : {std::pair{Method::cvode, "CV_TOO_MUCH_WORK"}, std::pair{Method::arkode, "ARK_TOO_MUCH_WORK"}}) {
    s.method = method;
    try {
      solve(*m, y0, 0.0, {100.0}, s);
      FAIL() << "5 steps cannot reach t = 100";
    } catch (const SolveError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(flag), std::string::npos) << what;
      EXPECT_NE(what.find("failed at t = "), std::string::npos) << what;
      EXPECT_EQ(e.exit_code(), exit_failed);
    }
  }
}

TEST(Sensitivities, MatchCentralFiniteDifferencesOfTheForwardSolve) {
  const std::vector<std::string> names = {"D0", "xi", "eta"};
  const std::map<std::string, double> base = {{"D0", 0.8}, {"xi", 1.1}, {"eta", 0.3}};
  auto m = make("cahn_hilliard", {32, 16.0}, base);
  const std::vector<double> y0 = random_state(*m, 0.1, 0.2);
  SolverSettings s;  // the tolerances a fit would use
  s.rtol = 1e-8;
  s.atol = 1e-10;
  const std::vector<double> times = {4.0, 8.0};
  const Trajectory tr = solve(*m, y0, 0.0, times, s, names);
  ASSERT_EQ(tr.dy_dp.size(), names.size());
  for (std::size_t k = 0; k < names.size(); ++k) {
    // Central differences with a relative step 1e-3: truncation ~ 1e-6 relative, and the forward
    // solves' error ~ 1e-8 divided by the step ~ 1e-5; the sensitivities' own error control is
    // at rtol 1e-8 too. 1e-3 of the sensitivity's scale bounds all three.
    const double h = 1e-3 * base.at(names[k]);
    auto plus = base, minus = base;
    plus[names[k]] += h;
    minus[names[k]] -= h;
    auto mp = make("cahn_hilliard", {32, 16.0}, plus), mm = make("cahn_hilliard", {32, 16.0}, minus);
    const auto yp = solve(*mp, y0, 0.0, times, s).y.back(), ym = solve(*mm, y0, 0.0, times, s).y.back();
    const std::vector<double>& sens = tr.dy_dp[k].back();
    double scale = 0, err = 0;
    for (std::size_t i = 0; i < sens.size(); ++i) {
      scale = std::max(scale, std::abs(sens[i]));
      err = std::max(err, std::abs(sens[i] - (yp[i] - ym[i]) / (2 * h)));
    }
    EXPECT_GT(scale, 0.0) << names[k];
    EXPECT_LT(err, 1e-3 * scale) << names[k] << ": " << err / scale;
  }
}

}  // namespace

}  // namespace drumseg::continuum::test
