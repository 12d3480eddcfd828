// Levenberg-Marquardt for a least-squares problem min |r(x)|^2 with a Jacobian the caller supplies
// (CVODES sensitivities or difference quotients): steps solve (J^T J + lambda diag(J^T J)) dx = -J^T r,
// lambda shrinks after a step that lowers the cost and grows after one that does not (or whose
// residual could not be computed: the evaluation throws). A step from the exact Jacobian that would
// lower the cost by less than the tolerances ends the minimisation where it is, at that Jacobian.
#pragma once

#include <functional>
#include <vector>

namespace drumseg::coupling {

// What an evaluation must give: the residual alone; with a Jacobian that may reuse columns the
// problem computed at an earlier x (cheaper; LeastSquaresEvaluation::approximate says when it did);
// or with the exact Jacobian at x.
enum class Jacobian { none, updated, exact };

struct LeastSquaresEvaluation {
  std::vector<double> residual;
  std::vector<std::vector<double>> jacobian;  // [parameter][residual]; empty if not asked for
  bool approximate = false;                   // some columns are from an earlier x
};

// Evaluates r(x) and, unless Jacobian::none, dr/dx.
using LeastSquaresProblem = std::function<LeastSquaresEvaluation(const std::vector<double>& x, Jacobian need)>;

struct LevenbergOptions {
  int max_iterations = 40;
  // Converged: an accepted step lowered the cost by less than this fraction. For weighted residuals
  // the cost is ~ n, so 1e-6 is a chi^2 change of ~1e-6 n, far below the 1 of one standard error.
  double cost_tolerance = 1e-6;
  // Converged also when the decrease is below chi2_tolerance * cost / (residuals - parameters):
  // in units of the residual variance, a chi^2 change of 0.01 moves the parameters by ~0.1
  // standard error along the flattest direction.
  double chi2_tolerance = 0.01;
  double step_tolerance = 1e-7;  // converged: |dx_i| < step_tolerance (1 + |x_i|) for all i
  double lambda0 = 1e-3;
  // A step is shortened to |dx_i| <= max_step (in log p, a factor e^2): the linearisation of a
  // nonlinear model rarely holds further, and far-off trial parameters can make the model stiff.
  double max_step = 2;
  // Lower bounds on x (empty: none): a step is cut at a bound, and a variable on its bound that the
  // descent direction pushes out is held there for that step (an active set), so that the others
  // still move.
  std::vector<double> lower;
  std::function<void(int iteration, double cost)> on_iteration;  // after each iteration
  // Steps from updated Jacobians (Jacobian::updated), and once they converge, steps from the exact
  // one until those converge too: the minimum is the same, the costly columns are computed less
  // often. An updated Jacobian whose step gains less than 1/4 of its prediction is replaced by the
  // exact one. Alone, for minimisations that start near their minimum (a profile point from its
  // neighbour's): from far, the updated steps can lead to another minimum or use up
  // max_iterations (then updated_when_near).
  bool updated_jacobians = false;
  // With updated_jacobians: whether the steps end on the exact Jacobian (above). Without, they stop
  // where the updated steps converge, at_x approximate: for a minimisation whose result only
  // starts another (an iteratively reweighted fit's passes before the last).
  bool exact_at_end = true;
  // With updated_jacobians: an updated Jacobian only after an exact one whose undamped-like step
  // (lambda <= lambda0) gained at least 3/4 of what it predicted, i.e. where the minimisation is
  // near enough for the linearisation to hold; exact ones before (for a minimisation from far).
  bool updated_when_near = false;
};

struct LevenbergResult {
  std::vector<double> x;
  LeastSquaresEvaluation at_x;  // residual and exact Jacobian at x
  double cost = 0;              // |r|^2
  int iterations = 0;
  bool converged = false;
};

// `at_x0`: the residual and Jacobian at x0 where the caller has them (else evaluated here).
LevenbergResult levenberg_marquardt(const LeastSquaresProblem& problem, std::vector<double> x0,
                                    const LevenbergOptions& options = {}, const LeastSquaresEvaluation* at_x0 = nullptr);

}  // namespace drumseg::coupling
