// Levenberg-Marquardt on updated (approximate) Jacobians: it converges to the minimum of the exact
// one, and the Jacobian it ends on is exact.
#include "coupling/levenberg.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace drumseg::coupling {
namespace {

// r(x) = A x - b with A 3 x 2; the updated Jacobian's second column leans out of A's range (by 0.3
// of the normal n to it), so steps from it alone stop where J'^T r = 0, away from the least-squares
// solution x* (A^T r = 0, r* along n). (A J' = A M of the exact columns would share x*.)
TEST(Levenberg, UpdatedJacobiansConvergeToTheExactMinimum) {
  const double a[3][2] = {{1, 0.5}, {0.2, 2}, {1, 1}}, b[3] = {1, 2, 3};
  const double n[3] = {a[1][0] * a[2][1] - a[2][0] * a[1][1], a[2][0] * a[0][1] - a[0][0] * a[2][1],
                       a[0][0] * a[1][1] - a[1][0] * a[0][1]};  // the columns' cross product
  int exact_calls = 0;
  const LeastSquaresProblem problem = [&](const std::vector<double>& x, Jacobian need) {
    LeastSquaresEvaluation e;
    for (int i = 0; i < 3; ++i) e.residual.push_back(a[i][0] * x[0] + a[i][1] * x[1] - b[i]);
    if (need == Jacobian::none) return e;
    e.approximate = need == Jacobian::updated;
    exact_calls += !e.approximate;
    e.jacobian.assign(2, std::vector<double>(3));
    for (int i = 0; i < 3; ++i) {
      e.jacobian[0][i] = a[i][0];
      e.jacobian[1][i] = a[i][1] + (e.approximate ? 0.3 * n[i] : 0.0);
    }
    return e;
  };
  LevenbergOptions o;
  o.updated_jacobians = true;
  o.cost_tolerance = 1e-14;
  o.chi2_tolerance = 0;
  const LevenbergResult r = levenberg_marquardt(problem, {0, 0}, o);
  // x* from the normal equations A^T A x = A^T b, solved by hand (2 x 2).
  double n00 = 0, n01 = 0, n11 = 0, g0 = 0, g1 = 0;
  for (int i = 0; i < 3; ++i) {
    n00 += a[i][0] * a[i][0], n01 += a[i][0] * a[i][1], n11 += a[i][1] * a[i][1];
    g0 += a[i][0] * b[i], g1 += a[i][1] * b[i];
  }
  const double det = n00 * n11 - n01 * n01;
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x[0], (n11 * g0 - n01 * g1) / det, 1e-6);
  EXPECT_NEAR(r.x[1], (n00 * g1 - n01 * g0) / det, 1e-6);
  EXPECT_FALSE(r.at_x.approximate);
  EXPECT_GE(exact_calls, 1);

  // The approximate steps alone stop elsewhere: the exact phase is what the result above tests.
  const LeastSquaresProblem stale = [&](const std::vector<double>& x, Jacobian need) {
    LeastSquaresEvaluation e = problem(x, need == Jacobian::none ? need : Jacobian::updated);
    e.approximate = false;
    return e;
  };
  const LevenbergResult s = levenberg_marquardt(stale, {0, 0}, o);
  EXPECT_GT(std::hypot(s.x[0] - r.x[0], s.x[1] - r.x[1]), 1e-3);
}

}  // namespace
}  // namespace drumseg::coupling
