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

// Band plateaus c = phi_mid +- phi_amp: fitted (phi_amp as a parameter), held at the run's own,
// or fitted where the run has grain counts (a DEM run, whose bands need not be pure).
enum class Plateau { automatic, fitted, held };

struct FitOptions {
  std::string model;
  // The parameters to fit instead of the model's list (docs/coupling.md, Fit); an empty list fits
  // the start state alone (the frozen baseline of `select`).
  std::optional<std::vector<std::string>> fitted;
  Plateau plateau = Plateau::automatic;
  // Profile-likelihood intervals of every fitted parameter (else from the curvature alone).
  bool profile = true;
  // With `profile`, the parameters given profile intervals (empty: every fitted one); the others
  // get the curvature's.
  std::vector<std::string> profiled;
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
  // How far from the estimate x-hat an interval bound is sought: ln 1000 for a log parameter (a
  // factor 1000 either way), else 10 max(1, |x-hat|). A side whose bound lies beyond is open.
  double reach(double x_hat) const;
};

const char* scale_name(FittedParameter::Scale s);
FittedParameter::Scale scale_from_name(const std::string& name);  // throws std::invalid_argument

// What the data say of one fitted parameter: its interval at the 2-sigma level of the profile
// likelihood (Delta chi^2 = 4) or of the curvature; `determined` when bounded on both sides
// within the reach, `bounded` on one side, `undetermined` on neither.
enum class Determination { determined, bounded, undetermined };
const char* determination_name(Determination d);
Determination determination_from_name(const std::string& name);  // throws std::invalid_argument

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
  // Jacobian::updated with sensitivities integrates the model parameters' alone and takes the
  // start profile's columns from the last exact Jacobian (those are most of the cost: one per cell).
  LeastSquaresEvaluation evaluate(const std::vector<double>& x, Jacobian need, JacobianMethod method);
  // The residuals' layout: the fitted frames (t0 first, the start state's own observation), and
  // how many of the residuals, from the first, are of c_small.
  const std::vector<int>& frames() const { return frames_; }
  // Where the run has counts: each c_small entry's sigma recomputed at the model's c at x (the
  // random mixture at the slice's solid volume), so that the weights do not follow the noise.
  // Returns false (and changes nothing) where the run has none. `at_x`, the evaluation at x with
  // the weights before, is whitened anew with the new ones (residual and Jacobian alike), and its
  // start-profile columns are those Jacobian::updated reuses.
  bool reweight(const std::vector<double>& x, LeastSquaresEvaluation* at_x = nullptr);
  bool weights_follow_model() const;  // whether reweight does anything: the run has counts
  std::size_t small_residuals() const { return small_residuals_; }
  // Sum of ln sigma over the c_small residuals: the Gaussian likelihood's normalisation, which
  // differs between models where sigma follows each model's c (reweight).
  double small_log_sigma() const;
  // The trajectory at x through the held-out window (and frames of both windows).
  continuum::Trajectory trajectory(const std::vector<double>& x, bool through_holdout);
  continuum::Model& model() { return *model_; }
  double t0() const;
  // Jacobians that fell back from sensitivities to difference quotients (a solve failure).
  int sensitivity_fallbacks() const { return sensitivity_fallbacks_; }
  const std::string& fallback_reason() const { return fallback_reason_; }  // the last one

private:
  void set(const std::vector<double>& x);
  // The trajectory at the current x with dy/dx for the CVODES parameters `names` from dy0/dx.
  continuum::Trajectory sensitivity_solve(const std::vector<double>& times, const std::vector<std::string>& names,
                                          const std::vector<std::vector<double>>& dy0);
  // From this many sensitivities on, they are integrated in two halves on two threads.
  static constexpr std::size_t kSplitSensitivities = 16;
  std::vector<double> residuals(const continuum::Trajectory& tr) const;
  // Noise correlated from frame to frame as AR(1): r'_t = (r_t - rho r_t-1) / sqrt(1 - rho^2) along
  // each cell's frames (Prais-Winsten), so that the whitened residuals are independent.
  void whiten(std::vector<double>& r) const;

  struct Entry {
    double sigma = 0;       // the observation's standard deviation
    long previous = -1;     // the same cell's entry in the frame before, -1 if none
    double rho = 0;         // the field's frame-to-frame correlation
    double volume = 0;      // the slice's solid volume where sigma follows the model (0: fixed)
  };

  const Observations& obs_;
  FitOptions options_;
  Window window_;
  std::unique_ptr<continuum::Model> model_;
  std::unique_ptr<continuum::Model> helper_;  // the second half's copy (CVODES perturbs a model's parameters)
  std::vector<FittedParameter> fitted_;
  std::vector<double> start_values_;
  std::vector<std::string> field_names_;
  std::vector<const ObservedField*> observed_;
  std::vector<double> profile_, y0_;
  // The start profile's Jacobian columns (whitened) of the last exact Jacobian (empty: none yet),
  // and the fitted parameters (x) they were integrated at; Jacobian::updated reuses them within
  // kReuseDistance of those in every x (a 5 % change of a log parameter).
  std::vector<std::vector<double>> start_columns_;
  std::vector<double> start_columns_at_;
  static constexpr double kReuseDistance = 0.05;
  static constexpr double kProfileReuseDistance = 0.25;
  std::vector<int> frames_;
  std::vector<Entry> entries_;
  std::size_t small_residuals_ = 0;
  int sensitivity_fallbacks_ = 0;
  std::string fallback_reason_;
};

FitRecord fit(const Observations& obs, const FitOptions& options);

// A fit's parameter covariance in x with the start state profiled out: the inverse of the Schur
// complement A_pp - A_pu A_uu^+ A_up of the normal matrix A = J^T J (the start state's block by
// pseudo-inverse, so that a singular one removes only the directions it cannot see), times `scale`.
// A parameter in a direction the data leave flat gets an infinite variance; the others keep theirs.
std::vector<double> profiled_covariance(const std::vector<std::vector<double>>& jacobian, std::size_t parameters,
                                        double scale);

// The covariance of every fitted variable in x, the start profile's cells included: `scale` times
// the pseudo-inverse of A = J^T J in units of its diagonal (row-major, nx x nx). Directions the data
// leave flat (eigenvalue below 1e-12 of the unit diagonal) are given no variance: a forecast
// refuses a fit whose parameters lie in one, and a start cell no observation sees moves none.
std::vector<double> joint_covariance(const std::vector<std::vector<double>>& jacobian, double scale);

// JSON of a fit: parameters (name -> value, stderr), misfit, aic, bic, holdout_error, converged, ...
std::string fit_json(const FitRecord& fit, const Observations& obs);
// A number as JSON: 10 significant digits, null when not finite.
std::string json_number(double v);

}  // namespace drumseg::coupling
