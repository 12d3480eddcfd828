// Time integration of a continuum model: CVODE BDF (CVODES, optionally with forward
// sensitivities), ARKODE's diagonally implicit Runge-Kutta (ARKStep, fully implicit), both with
// a banded Newton solver and the model's analytic Jacobian, and the classical explicit
// Runge-Kutta reference whose step is bounded by the stability limit (~ dz^4 for the
// fourth-order operator). Failures throw SolveError with SUNDIALS' own reason and the time reached.
#pragma once

#include "continuum/model.hpp"

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace drumseg::continuum {

enum class Method { cvode, arkode, explicit_rk4 };
const char* method_name(Method m);

inline constexpr int exit_refused = 2;  // bad input, e.g. an explicit step above the limit
inline constexpr int exit_failed = 3;   // the integration failed or blew up

class SolveError : public std::runtime_error {
public:
  SolveError(const std::string& what, int exit_code) : std::runtime_error(what), code_(exit_code) {}
  int exit_code() const { return code_; }

private:
  int code_;
};

struct SolverSettings {
  Method method = Method::cvode;
  double rtol = 1e-6;
  double atol = 1e-9;
  long max_steps = 1000000;        // per output interval (SUNDIALS' mxstep)
  bool analytic_jacobian = true;   // false: SUNDIALS' banded difference quotients
  double dt = 0;                   // explicit step; 0 takes kDefaultStabilityFraction of the limit
  bool allow_unstable = false;     // explicit: take a step above the limit (the blow-up is detected)
};

// The default explicit step, as a fraction of the computed stability limit.
inline constexpr double kDefaultStabilityFraction = 0.5;

struct Statistics {
  long steps = 0;
  long rhs_evaluations = 0;   // right-hand sides, including those of difference quotients
  long jacobian_evaluations = 0;
  double explicit_dt_limit = 0;  // explicit only: the computed stability limit (rotations)
  double dt = 0;                 // explicit only: the step taken
};

// The solution at the output times and, for the chosen parameters, dy/dp (CVODES forward
// sensitivities): dy_dp[parameter][time][unknown].
struct Trajectory {
  std::vector<double> times;
  std::vector<std::vector<double>> y;
  std::vector<std::string> parameters;
  std::vector<std::vector<std::vector<double>>> dy_dp;
  Statistics statistics;
};

// Called with each output time and state; the first call is (t0, y0).
using FrameSink = std::function<void(double t, const std::vector<double>& y)>;

Statistics integrate(Model& model, std::vector<double> y0, double t0, const std::vector<double>& output_times,
                     const SolverSettings& settings, const FrameSink& frame);

// The trajectory on the output grid; sensitivities (CVODE only) for the named parameters,
// starting from dy0/dp (initial_sensitivities[parameter], zero if empty) for an initial state
// that itself depends on the parameters.
Trajectory solve(Model& model, const std::vector<double>& y0, double t0, const std::vector<double>& output_times,
                 const SolverSettings& settings, const std::vector<std::string>& sensitivity_parameters = {},
                 const std::vector<std::vector<double>>& initial_sensitivities = {});

// The largest stable step of the classical RK4 for the model linearised at (t, y): the
// Gershgorin bound rho of the Jacobian's spectrum and RK4's reach on the negative real axis.
double explicit_stability_limit(const Model& model, double t, const std::vector<double>& y);

// The step the explicit integrator allows: the stability limit at the initial state and at the
// saturated plateaux u = +-kPlateauProbe (where f'' and so the spectrum are largest), whichever
// is smallest, since a run that starts near u = 0 ends in bands.
double explicit_step_limit(const Model& model, double t0, const std::vector<double>& y0);
// Plateaux of saturated bands with the overshoot a wall affinity ~ 0.5 gives (|u| ~ 1.07).
inline constexpr double kPlateauProbe = 1.1;

}  // namespace drumseg::continuum
