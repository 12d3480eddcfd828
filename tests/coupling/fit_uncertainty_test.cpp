// What a fit says it determined: the profiled covariance against an independent calculation, a
// field without dynamics marked undetermined with no forecast, and select refusing a fit that did
// not converge.
#include "coupling/fit.hpp"
#include "coupling/select.hpp"
#include "synthetic.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>

namespace drumseg::coupling {
namespace {

// J = [J_p | J_u]: 2 parameters, 3 start-state columns of which two are equal (a singular start
// block). The profiled covariance is then that of the parameters with the duplicate dropped, the
// exact inverse of the Schur complement computed here with a full-rank start block.
TEST(ProfiledCovariance, ASingularStartBlockKeepsTheParametersUncertainty) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 1);
  const int n = 40;
  std::vector<std::vector<double>> j(5, std::vector<double>(n));
  for (int c : {0, 1, 2, 3})
    for (double& v : j[c]) v = g(rng);
  j[4] = j[3];
  const std::vector<double> cov = profiled_covariance(j, 2, 1.0);
  Eigen::MatrixXd full(n, 4);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < 4; ++c) full(r, c) = j[c][r];
  const Eigen::MatrixXd a = full.transpose() * full;
  const Eigen::MatrixXd schur = a.topLeftCorner(2, 2) - a.topRightCorner(2, 2) * a.bottomRightCorner(2, 2).inverse() * a.bottomLeftCorner(2, 2);
  const Eigen::MatrixXd expected = schur.inverse();
  for (int p = 0; p < 2; ++p)
    for (int q = 0; q < 2; ++q) EXPECT_NEAR(cov[p * 2 + q], expected(p, q), 1e-10 * std::abs(expected(p, p))) << p << q;
}

// A parameter column that is a combination of start-state columns is not determined: infinite
// variance; the other parameter keeps a finite one.
TEST(ProfiledCovariance, AParameterTheStartStateMimicsIsUndetermined) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0, 1);
  std::vector<std::vector<double>> j(4, std::vector<double>(30));
  for (int c : {0, 2, 3})
    for (double& v : j[c]) v = g(rng);
  for (int r = 0; r < 30; ++r) j[1][r] = 0.5 * j[2][r] - 2 * j[3][r];
  const std::vector<double> cov = profiled_covariance(j, 2, 1.0);
  EXPECT_TRUE(std::isfinite(cov[0]));
  EXPECT_TRUE(std::isinf(cov[3]));
}

// A field with no dynamics (the start profile held, DEM-like noise): nothing evolves, so the
// Cahn-Hilliard fit cannot bound D0 from below (D0 -> 0 explains the data as well) and its
// dynamics are not determined; the record says why, which is what predict refuses on.
TEST(FitUncertainty, AStaticFieldLeavesTheDynamicsUndetermined) {
  testing::Truth t = testing::cahn_hilliard_truth();
  t.parameters.emplace_back("D0", 0.0);  // the later entry wins: frozen
  t.slice_volume = testing::kRunBSliceVolume;
  t.correlation = testing::kRunCFrameCorrelation;
  FitOptions o;
  o.model = "cahn_hilliard";
  o.from = 0;
  o.to = 14;
  const FitRecord f = fit(testing::synthetic(t, 2), o);
  std::printf("%s\n", fit_json(f, testing::synthetic(t, 2)).c_str());
  ASSERT_EQ(f.fitted[0], "D0");
  EXPECT_TRUE(std::isnan(f.lower[0])) << "D0 bounded below on a static field";
  EXPECT_NE(f.status[0], "determined");
  EXPECT_FALSE(f.dynamics_determined());
  EXPECT_NE(f.undetermined_reason().find("D0"), std::string::npos) << f.undetermined_reason();
}

// Fits stopped before convergence (one iteration from a start far off, the frozen baseline's too)
// are listed but not ranked: select chooses none rather than an unconverged fit.
TEST(FitUncertainty, SelectDoesNotRankAFitThatDidNotConverge) {
  const testing::Truth t = testing::cahn_hilliard_truth();
  FitOptions o;
  o.from = 0;
  o.to = 14;
  o.profile = false;
  o.levenberg.max_iterations = 1;
  o.start = {{"D0", 1.6}, {"xi", 0.7}, {"eta", 0.0}};
  const Selection s = select_model(testing::synthetic(t, 11), o);
  std::printf("%s\n", selection_json(s).c_str());
  bool listed = false;
  for (const Candidate& c : s.ranking) {
    if (c.model == s.chosen) {
      EXPECT_TRUE(c.fit.converged) << c.model;
    }
    if (c.ok && !c.fit.converged) {
      listed = true;
      EXPECT_NE(c.model, s.chosen);
      EXPECT_FALSE(c.eligible());
    }
  }
  EXPECT_TRUE(listed) << "no unconverged fit to refuse in this setting";
  EXPECT_EQ(s.chosen, "") << s.reason;
  EXPECT_NE(s.reason.find("converge"), std::string::npos) << s.reason;
}

}  // namespace
}  // namespace drumseg::coupling
