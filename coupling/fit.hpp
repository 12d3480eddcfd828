// `drumseg fit`: fit a continuum model to a run's slice fields over a time window by
// Levenberg-Marquardt, with the Jacobian from CVODES forward sensitivities (or central difference
// quotients), and judge it on a held-out later window (docs/coupling.md, Fit).
#pragma once

#include "continuum/integrate.hpp"
#include "coupling/fit_record.hpp"
#include "coupling/levenberg.hpp"
#include "coupling/mapping.hpp"

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace drumseg::coupling {

enum class JacobianMethod { sensitivities, differences };

struct FitOptions {
  std::string model;
  std::optional<double> from, to, holdout_to;              // rotations; defaults in resolve_window
  JacobianMethod jacobian = JacobianMethod::sensitivities;
  std::vector<std::pair<std::string, double>> start;       // start (or held) values of parameters
  double start_half_width = 0.5;                           // rotations, for start_profile
  double difference_step = 1e-4;                           // of the fd Jacobian, in x
  // A trial parameter set that needs more steps than this between two frames is rejected (LM
  // takes a shorter step) rather than integrated at great cost.
  continuum::SolverSettings solver{.max_steps = 20000};
  LevenbergOptions levenberg;
};

struct Window {
  double from = 0, to = 0, holdout_to = 0;  // rotations
  int first = 0;                             // frame of the model's start (t0)
  std::vector<int> frames;                   // fitted frames: first < f, rotations <= to
  std::vector<int> holdout;                  // rotations in (to, holdout_to]
};

// The default window: from the rotation where the radial segregation settled (the first frame for
// a run without /series/rsi) over 2/3 of the rest, held out: the remaining third. Throws
// std::invalid_argument naming --from/--to/--holdout-to when a bound lies outside the run.
Window resolve_window(const Observations& obs, const FitOptions& options);

// A fitted parameter and the variable x it is fitted in: log p for positive parameters; p^2 for a
// coupling that acts only through its square and 1 / p for a rate whose fast limit is a regime of
// the model, so that p = 0 or p = infinity is a point with a slope of the cost rather than a flat
// plateau at x = -inf or +inf that traps the minimisation; p itself for the rest.
struct FittedParameter {
  enum class Scale { linear, log, square, reciprocal };
  std::string name;
  Scale scale = Scale::linear;
  double to_x(double p) const;
  double from_x(double x) const;  // throws std::domain_error for x <= 0 of square or reciprocal
  double dp_dx(double p) const;
  double lower_x() const;         // lower bound of x, -inf where none
};

// The least-squares problem of one model on one window: weighted residuals
// (model - observed) / noise of each fitted field, in x (FittedParameter) and the start profile.
class FitProblem {
public:
  FitProblem(const Observations& obs, const FitOptions& options);
  ~FitProblem();
  FitProblem(const FitProblem&) = delete;
  FitProblem& operator=(const FitProblem&) = delete;

  const std::vector<FittedParameter>& fitted() const { return fitted_; }
  const Window& window() const { return window_; }
  std::vector<double> start_x() const;
  std::vector<double> to_parameters(const std::vector<double>& x) const;
  std::vector<double> lower_bounds() const;  // of x, -inf where none
  LeastSquaresEvaluation evaluate(const std::vector<double>& x, bool with_jacobian, JacobianMethod method);
  // The trajectory at x through the held-out window (and frames of both windows).
  continuum::Trajectory trajectory(const std::vector<double>& x, bool through_holdout);
  continuum::Model& model() { return *model_; }
  double t0() const;
  // Jacobians that fell back from sensitivities to difference quotients (a solve failure).
  int sensitivity_fallbacks() const { return sensitivity_fallbacks_; }
  const std::string& fallback_reason() const { return fallback_reason_; }  // the last one

private:
  void set(const std::vector<double>& x);
  std::vector<double> residuals(const continuum::Trajectory& tr) const;

  const Observations& obs_;
  FitOptions options_;
  Window window_;
  std::unique_ptr<continuum::Model> model_;
  std::vector<FittedParameter> fitted_;
  std::vector<double> start_values_;
  std::vector<std::string> field_names_;
  std::vector<const ObservedField*> observed_;
  std::vector<double> profile_, y0_;
  int sensitivity_fallbacks_ = 0;
  std::string fallback_reason_;
};

FitRecord fit(const Observations& obs, const FitOptions& options);

// JSON of a fit: parameters (name -> value, stderr), misfit, aic, bic, holdout_error, converged, ...
std::string fit_json(const FitRecord& fit, const Observations& obs);
// A number as JSON: 10 significant digits, null when not finite.
std::string json_number(double v);

}  // namespace drumseg::coupling
