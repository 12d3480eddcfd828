// What a fit leaves in a run file under /fits/<model>/, and what predict, compare and report
// read back: the fitted parameters with their uncertainty, the model's grid and every parameter
// needed to rebuild it, the fit window and its held-out continuation, and the model state at the
// data's end, from which a prediction continues.
#pragma once

#include "fields/h5.hpp"

#include <string>
#include <utility>
#include <vector>

namespace drumseg::coupling {

struct FitRecord {
  std::string model;
  int cells = 0;        // the model's grid: cells over [0, length]
  double length = 0;    // m
  // Every parameter of the model (fitted or held fixed), enough to rebuild it.
  std::vector<std::pair<std::string, double>> parameters;
  std::vector<std::string> fitted;         // the names that were fitted, in the order below
  std::vector<double> values, stderrs;     // per fitted parameter (stderr inf: not determined)
  std::vector<double> correlation;         // fitted x fitted, row-major
  // Per fitted parameter: the 2-sigma interval [lower, upper] (NaN: open on that side) and what it
  // says (docs/coupling.md, Uncertainty): determined, bounded or undetermined.
  std::vector<double> lower, upper;
  std::vector<std::string> status;
  std::string interval_method;             // "profile" or "curvature"
  // The noise model: "counts" (random-mixture sigma per slice) or "frame differences"; the
  // residuals' rms in its units (1: the noise is the model's), the frames' lag-1 correlation of
  // c_small and the independent observations it leaves of the criterion's (n (1 - rho) / (1 + rho)).
  std::string noise_model;
  double noise_scale = 0, frame_correlation = 0, effective_observations = 0;
  // The information criteria are of the c_small residuals alone (t0 and the window's frames),
  // the same observations for every model on the same window.
  long criterion_observations = 0;
  double from_rotations = 0, to_rotations = 0;           // the fit window
  double holdout_from_rotations = 0, holdout_to_rotations = 0;
  long observations = 0;                   // residuals in the window
  double misfit = 0;                       // root-mean-square residual over the window (c_small units)
  double aic = 0, bic = 0;
  double holdout_error = 0;                // root-mean-square residual over the held-out window
  bool converged = false;
  int iterations = 0;
  std::vector<double> rotations;           // frames of the window
  std::vector<double> observed, fitted_field, residual;  // [frames x cells] c_small
  // The model state (Model::size()) integrated with the fitted parameters to the end of the data
  // the fit used (the held-out window's end), where a prediction continues.
  std::vector<double> end_state;
  double end_state_rotations = 0;
  // The fitted variables at the estimate, x (per fitted parameter, on its scale: linear, log,
  // square or reciprocal) then the start profile (u per cell), and their joint covariance
  // [x x x], row-major: what a prediction band draws from. Empty in a record written before.
  std::vector<std::string> fitted_scales;
  std::vector<double> x_estimate, x_covariance;

  // Converged, and every fitted parameter determined: what a forecast may stand on.
  bool dynamics_determined() const;
  // Why not, in a sentence; empty when the dynamics are determined.
  std::string undetermined_reason() const;
};

void write_fit(fields::h5::File& run, const FitRecord& fit);  // replaces /fits/<model>
FitRecord read_fit(const fields::h5::File& run, const std::string& model);
std::vector<std::string> fitted_models(const fields::h5::File& run);  // names under /fits, sorted

}  // namespace drumseg::coupling
