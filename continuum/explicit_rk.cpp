// The explicit reference: classical fourth-order Runge-Kutta with a fixed step, shortened only
// to land on the output times. Its step must stay below the stability limit (integrate.cpp);
// a step above it is refused unless allow_unstable, and then the blow-up is detected.
#include "continuum/steppers.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace drumseg::continuum::detail {

namespace {

// Physical states are O(1) (|u| stays near the plateaux +-1, angles near theta0): a state a
// thousand times larger than the initial one can only come from an unstable step.
constexpr double kBlowUpFactor = 1e3;

double max_abs(const std::vector<double>& y) {
  double m = 0;
  for (double v : y) m = std::max(m, std::isfinite(v) ? std::abs(v) : HUGE_VAL);
  return m;
}

}  // namespace

Statistics run_explicit(Model& model, std::vector<double> y, double t0, const std::vector<double>& times,
                        const SolverSettings& s, const FrameSink& frame) {
  const std::size_t n = y.size();
  std::vector<double> k1(n), k2(n), k3(n), k4(n), tmp(n);
  const double bound = kBlowUpFactor * (1 + max_abs(y));
  Statistics st;
  st.dt = s.dt;
  double t = t0;
  frame(t0, y);
  for (double tout : times) {
    if (tout <= t0) continue;
    while (t < tout) {
      // A step that would end within a round-off of tout ends on it instead.
      const double h = (tout - t) <= s.dt * (1 + 1e-12) ? tout - t : s.dt;
      model.rhs(t, y.data(), k1.data());
      for (std::size_t i = 0; i < n; ++i) tmp[i] = y[i] + 0.5 * h * k1[i];
      model.rhs(t + 0.5 * h, tmp.data(), k2.data());
      for (std::size_t i = 0; i < n; ++i) tmp[i] = y[i] + 0.5 * h * k2[i];
      model.rhs(t + 0.5 * h, tmp.data(), k3.data());
      for (std::size_t i = 0; i < n; ++i) tmp[i] = y[i] + h * k3[i];
      model.rhs(t + h, tmp.data(), k4.data());
      for (std::size_t i = 0; i < n; ++i) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
      t = (h == tout - t) ? tout : t + h;
      ++st.steps;
      st.rhs_evaluations += 4;
      if (max_abs(y) > bound) {
        std::ostringstream what;
        what << "explicit RK4 blew up at t = " << t << " rotations after " << st.steps << " steps: max |y| = "
             << max_abs(y) << " (dt = " << s.dt << " rotations)";
        throw SolveError(what.str(), exit_failed);
      }
    }
    frame(t, y);
  }
  return st;
}

}  // namespace drumseg::continuum::detail
