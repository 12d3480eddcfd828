// `drumseg select`: fit every registered model on the same data and window and choose the simplest
// model the data support (docs/coupling.md, Selection).
#pragma once

#include "coupling/fit.hpp"
#include "coupling/selection_margin.hpp"

#include <optional>
#include <string>
#include <vector>

namespace drumseg::coupling {

// The baseline without dynamics among the candidates: the start state held for ever (the
// Cahn-Hilliard model with D0 = 0 and nothing fitted but the start state).
inline constexpr const char* kFrozen = "frozen";

struct Candidate {
  std::string model;
  bool ok = false;
  std::string error;  // why the fit failed, if it did
  FitRecord fit;
  long small_residuals = 0;  // c_small residuals: the data every model is compared on
  int parameters = 0;        // fitted model parameters (the start state not counted)
  double aic_small = 0;      // the fit's AIC, of those residuals
  // Fitted and converged: only these are ranked.
  bool eligible() const { return ok && fit.converged; }
};

struct Selection {
  std::vector<Candidate> ranking;  // the chosen model first, then by aic_small
  std::string chosen, reason;
  // A dynamic model must lower the AIC on c_small below the frozen baseline's by more than this.
  double margin = 0;
  std::string margin_source;  // where the margin comes from (calibrated_margin, or given)
};

// The margin by which a more complex dynamic model must lower the AIC below a dynamic model's:
// not calibrated (the bootstrap's null fields are the baseline's alone).
inline constexpr double kModelMargin = 10;

// `options.model` is ignored; `options.start` entries apply to the models that have them. The
// candidates are fitted with curvature intervals; the chosen model is refitted from its estimate
// with profile intervals when `options.profile`. The margin: the bootstrap's for the case's cells,
// window frames and noise (calibrated_margin) unless given.
Selection select_model(const Observations& obs, const FitOptions& options, std::optional<double> margin = {});
std::string selection_json(const Selection& s);

// Every successful fit but the frozen baseline's into /fits/<model>, and the choice and its reason
// as attributes of /fits (`chosen`, `chosen_reason`), which the demo and the report read.
void write_selection(fields::h5::File& run, const Selection& s);
// The model `select` chose; empty when the run file holds no selection.
std::string chosen_model(const fields::h5::File& run);

}  // namespace drumseg::coupling
