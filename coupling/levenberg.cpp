#include "coupling/levenberg.hpp"

// GCC 12 reports Eigen's AVX-512 reductions as (maybe) uninitialized (a false positive inside the
// compiler's own intrinsics header) wherever they are inlined.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>

namespace drumseg::coupling {

namespace {

using Matrix = std::vector<double>;  // row-major n x n

double squared_norm(const std::vector<double>& r) {
  double s = 0;
  for (double v : r) s += v * v;
  return s;
}

Matrix normal_matrix(const std::vector<std::vector<double>>& j) {
  const std::size_t n = j.size(), m = n ? j[0].size() : 0;
  Eigen::MatrixXd jm(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(n));
  for (std::size_t p = 0; p < n; ++p)
    jm.col(static_cast<Eigen::Index>(p)) = Eigen::Map<const Eigen::VectorXd>(j[p].data(), static_cast<Eigen::Index>(m));
  // Column-major n x n: symmetric, so the same numbers as the row-major layout the solver reads.
  const Eigen::MatrixXd a = jm.transpose() * jm;
  return {a.data(), a.data() + n * n};
}

// Cholesky factor L (lower, row-major) of a; false if a is not positive definite.
bool cholesky(Matrix a, std::size_t n, Matrix& l) {
  l.assign(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k <= i; ++k) {
      double s = a[i * n + k];
      for (std::size_t m = 0; m < k; ++m) s -= l[i * n + m] * l[k * n + m];
      if (i == k) {
        if (!(s > 0)) return false;
        l[i * n + i] = std::sqrt(s);
      } else {
        l[i * n + k] = s / l[k * n + k];
      }
    }
  return true;
}

std::vector<double> cholesky_solve(const Matrix& l, std::size_t n, std::vector<double> b) {
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t m = 0; m < i; ++m) b[i] -= l[i * n + m] * b[m];
    b[i] /= l[i * n + i];
  }
  for (std::size_t i = n; i-- > 0;) {
    for (std::size_t m = i + 1; m < n; ++m) b[i] -= l[m * n + i] * b[m];
    b[i] /= l[i * n + i];
  }
  return b;
}

}  // namespace

LevenbergResult levenberg_marquardt(const LeastSquaresProblem& problem, std::vector<double> x0,
                                    const LevenbergOptions& opt, const LeastSquaresEvaluation* at_x0) {
  LevenbergResult res;
  res.x = std::move(x0);
  const Jacobian cheap = opt.updated_jacobians ? Jacobian::updated : Jacobian::exact;
  res.at_x = at_x0 ? *at_x0 : problem(res.x, cheap);
  res.cost = squared_norm(res.at_x.residual);
  const std::size_t n = res.x.size();
  double lambda = opt.lambda0;
  bool exact = false;  // steps from exact Jacobians only, once the updated ones have converged
  // Replaces an approximate Jacobian at x by the exact one; false where it was exact already.
  const auto make_exact = [&] {
    if (!res.at_x.approximate) return false;
    res.at_x = problem(res.x, Jacobian::exact);
    res.cost = squared_norm(res.at_x.residual);
    return true;
  };
  while (res.iterations < opt.max_iterations && !res.converged) {
    ++res.iterations;
    const auto& j = res.at_x.jacobian;
    const Matrix a = normal_matrix(j);
    std::vector<double> g(n, 0.0);
    for (std::size_t p = 0; p < n; ++p)
      for (std::size_t k = 0; k < j[p].size(); ++k) g[p] -= j[p][k] * res.at_x.residual[k];
    std::vector<bool> held(n, false);
    if (!opt.lower.empty())
      for (std::size_t p = 0; p < n; ++p) held[p] = res.x[p] <= opt.lower[p] && g[p] < 0;
    bool accepted = false, stale = false;
    // Retry the same linearisation with growing damping until a step lowers the cost.
    for (int attempt = 0; attempt < 12 && !accepted && !stale; ++attempt) {
      Matrix damped = a;
      for (std::size_t p = 0; p < n; ++p) damped[p * n + p] += lambda * std::max(a[p * n + p], 1e-300);
      std::vector<double> rhs = g;
      for (std::size_t p = 0; p < n; ++p)
        if (held[p]) {
          for (std::size_t q = 0; q < n; ++q) damped[p * n + q] = damped[q * n + p] = 0;
          damped[p * n + p] = 1;
          rhs[p] = 0;
        }
      Matrix l;
      if (!cholesky(damped, n, l)) {
        lambda *= 10;
        continue;
      }
      std::vector<double> dx = cholesky_solve(l, n, rhs);
      double longest = 0;
      for (double d : dx) longest = std::max(longest, std::abs(d));
      if (longest > opt.max_step)
        for (double& d : dx) d *= opt.max_step / longest;
      std::vector<double> trial = res.x;
      bool small = true;
      for (std::size_t p = 0; p < n; ++p) {
        trial[p] += dx[p];
        if (!opt.lower.empty() && trial[p] < opt.lower[p]) trial[p] = opt.lower[p], dx[p] = trial[p] - res.x[p];
        small = small && std::abs(dx[p]) < opt.step_tolerance * (1 + std::abs(res.x[p]));
      }
      // The decrease the linearisation predicts: |r|^2 - |r + J dx|^2 = 2 g.dx - dx^T A dx.
      double predicted = 0;
      for (std::size_t p = 0; p < n; ++p) {
        double adx = 0;
        for (std::size_t q = 0; q < n; ++q) adx += a[p * n + q] * dx[q];
        predicted += 2 * g[p] * dx[p] - dx[p] * adx;
      }
      LeastSquaresEvaluation e;
      try {
        e = problem(trial, Jacobian::none);
      } catch (const std::exception&) {
        lambda *= 10;  // e.g. the model blew up at these parameters: a shorter step
        continue;
      }
      const double cost = squared_norm(e.residual);
      // An approximate Jacobian whose step gains less than a quarter of what it predicts describes
      // the residuals no longer: the exact one is computed (at the new x where the step lowered
      // the cost, else here) rather than the damping grown on a stale linearisation.
      const bool poor = res.at_x.approximate && !(cost < res.cost - 0.25 * predicted);
      if (cost < res.cost) {
        const double drop = res.cost - cost, decrease = drop / res.cost;
        const double dof = std::max(1.0, static_cast<double>(res.at_x.residual.size()) - static_cast<double>(n));
        const bool converging = decrease < opt.cost_tolerance || small || drop < opt.chi2_tolerance * res.cost / dof;
        accepted = true;
        if (converging && !res.at_x.approximate) {
          // The exact Jacobian's own step gains less than the tolerance: converged here, where that
          // Jacobian is, rather than one step on at the cost of another.
          res.converged = true;
          break;
        }
        // Updated Jacobians once the exact linearisation predicts the steps well (where asked).
        const bool good = drop > 0.75 * predicted && lambda <= opt.lambda0;
        const bool near = !opt.updated_when_near || res.at_x.approximate || good;
        res.x = trial;
        res.at_x = problem(res.x, exact || poor || !near ? Jacobian::exact : cheap);
        res.cost = squared_norm(res.at_x.residual);
        // Near (above), the steps are Gauss-Newton's but for the damping, which then shrinks faster.
        lambda = std::max(lambda / (good ? 10 : 3), 1e-12);
        res.converged = converging;
      } else if (poor) {
        stale = true;
      } else {
        if (small) {
          res.converged = true;  // no lower cost within the step tolerance: a minimum
          break;
        }
        lambda *= 4;
      }
    }
    if (opt.on_iteration) opt.on_iteration(res.iterations, res.cost);
    if (stale) {
      make_exact();
      continue;
    }
    // No step lowered the cost even with a damping grown by 4^12: the cost is at a minimum to the
    // precision the residuals are computed with, or the approximate Jacobian's direction was not
    // a descent.
    if (res.converged || !accepted) {
      res.converged = true;
      if (opt.exact_at_end && make_exact()) {
        exact = true;
        res.converged = false;
      }
    }
  }
  if (opt.exact_at_end) make_exact();
  return res;
}

}  // namespace drumseg::coupling
