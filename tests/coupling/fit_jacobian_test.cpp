// The fit's Jacobian of the residual vector from CVODES forward sensitivities (chained through the
// output maps, with the start profile's initial sensitivities) against central differences of the
// forward solve, for every column: the model's fitted parameters and the start profile.
#include "coupling/fit.hpp"
#include "synthetic.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace drumseg::coupling {
namespace {

using testing::Truth;

void expect_sensitivities_match_differences(const Truth& truth, std::vector<std::pair<std::string, double>> at) {
  const Observations obs = testing::synthetic(truth, 3);
  FitOptions o;
  o.model = truth.model;
  o.from = 0;
  o.to = truth.until;
  o.start = std::move(at);
  // The quotients' step 1e-3 leaves a truncation error ~1e-6 and a solver noise ~rtol / 1e-3 =
  // 1e-5, both inside the 1e-4 asked of the sensitivities. (Tighter tolerances than 1e-8 are out
  // of reach of CVODES' difference-quotient sensitivity right-hand sides, ~eps^(2/3).)
  o.solver.rtol = 1e-8;
  o.solver.atol = 1e-10;
  o.solver.max_steps = 100000;
  o.difference_step = 1e-3;
  FitProblem p(obs, o);
  const auto x = p.start_x();
  const auto cv = p.evaluate(x, Jacobian::exact, JacobianMethod::sensitivities);
  const auto fd = p.evaluate(x, Jacobian::exact, JacobianMethod::differences);
  ASSERT_EQ(p.sensitivity_fallbacks(), 0) << p.fallback_reason();
  ASSERT_EQ(cv.jacobian.size(), fd.jacobian.size());
  ASSERT_EQ(cv.jacobian.size(), p.fitted().size() + static_cast<std::size_t>(obs.cells));
  for (std::size_t k = 0; k < cv.jacobian.size(); ++k) {
    double diff = 0, norm = 0;
    for (std::size_t i = 0; i < fd.jacobian[k].size(); ++i) {
      diff += std::pow(cv.jacobian[k][i] - fd.jacobian[k][i], 2);
      norm += std::pow(fd.jacobian[k][i], 2);
    }
    const std::string what = k < p.fitted().size() ? p.fitted()[k].name : "u0[" + std::to_string(k - p.fitted().size()) + "]";
    ASSERT_GT(norm, 0) << what;
    EXPECT_LT(std::sqrt(diff / norm), 1e-4) << truth.model << " " << what;
  }
}

Truth small(const std::string& model, std::vector<std::pair<std::string, double>> parameters) {
  Truth t;
  t.model = model;
  t.parameters = std::move(parameters);
  t.cells = 8;
  t.length = 8;
  t.until = 6;
  return t;
}

TEST(FitJacobian, CahnHilliardSensitivitiesMatchDifferences) {
  expect_sensitivities_match_differences(small("cahn_hilliard", {{"eta", 0.3}}),
                                         {{"D0", 1.2}, {"xi", 0.9}, {"eta", 0.2}});
}

TEST(FitJacobian, AransonTsimringSensitivitiesMatchDifferences) {
  expect_sensitivities_match_differences(
      small("aranson_tsimring", {{"theta0", 1.2}, {"alpha", 0.5}, {"gamma", 0.5}, {"angle_unit", 0.05}}),
      {{"D0", 1.2}, {"xi", 0.9}, {"eta", 0.2}, {"theta_c", 0.1}, {"theta0", 1.1}, {"alpha", 0.4}, {"gamma", 0.6},
       {"angle_unit", 0.05}});
}

TEST(FitJacobian, CoreMediatedSensitivitiesMatchDifferences) {
  expect_sensitivities_match_differences(
      small("core_mediated", {{"chi", 0.5}, {"core_range", 3.0}, {"exchange_rate", 0.5}, {"core_lifetime", 20.0}}),
      {{"D0", 1.2}, {"xi", 0.9}, {"eta", 0.2}, {"chi", 0.4}, {"core_range", 2.5}, {"exchange_rate", 0.6},
       {"core_lifetime", 25.0}});
}

// Jacobian::updated integrates the model parameters' sensitivities at the new x and takes the
// start profile's columns from the last exact Jacobian, bitwise; those depend on D0, so they differ
// from the exact ones at the new x (else reusing them would be no approximation to test).
TEST(FitJacobian, AnUpdatedJacobianReusesTheStartColumnsOfTheLastExactOne) {
  const Observations obs = testing::synthetic(small("cahn_hilliard", {{"eta", 0.3}}), 3);
  FitOptions o;
  o.model = "cahn_hilliard";
  o.from = 0;
  o.to = 6;
  FitProblem p(obs, o);
  std::vector<double> x = p.start_x();
  const LeastSquaresEvaluation before = p.evaluate(x, Jacobian::exact, JacobianMethod::sensitivities);
  EXPECT_FALSE(before.approximate);
  x[0] += 0.04;  // log D0: D0 4 % larger, within the reuse distance
  const LeastSquaresEvaluation updated = p.evaluate(x, Jacobian::updated, JacobianMethod::sensitivities);
  const LeastSquaresEvaluation exact = p.evaluate(x, Jacobian::exact, JacobianMethod::sensitivities);
  ASSERT_TRUE(updated.approximate);
  ASSERT_EQ(updated.jacobian.size(), exact.jacobian.size());
  const std::size_t np = p.fitted().size();
  double start_change = 0, start_norm = 0;
  for (std::size_t k = 0; k < exact.jacobian.size(); ++k) {
    double diff = 0, norm = 0;
    for (std::size_t i = 0; i < exact.jacobian[k].size(); ++i) {
      diff += std::pow(updated.jacobian[k][i] - exact.jacobian[k][i], 2);
      norm += std::pow(exact.jacobian[k][i], 2);
    }
    if (k < np) {
      // Integrated alone rather than beside the start profile's columns: other steps, within the
      // solver's tolerance (rtol 1e-6 of the default settings) of each other.
      EXPECT_LT(std::sqrt(diff / norm), 1e-4) << p.fitted()[k].name;
    } else {
      EXPECT_EQ(updated.jacobian[k], before.jacobian[k]) << "u0[" << k - np << "]";
      start_change += diff, start_norm += norm;
    }
  }
  EXPECT_GT(std::sqrt(start_change / start_norm), 1e-4);
  // Beyond the reuse distance an updated Jacobian is the exact one.
  x[0] += 0.5;
  EXPECT_FALSE(p.evaluate(x, Jacobian::updated, JacobianMethod::sensitivities).approximate);
}

}  // namespace
}  // namespace drumseg::coupling
