// Long-time prediction from a fit (`drumseg predict`): the fitted model, rebuilt from the fit
// record's parameters and grid, integrated by CVODE from the record's end state (the model state
// at the end of the data the fit used) far beyond the DEM, and what that says of coarsening:
// the band count N(t), the coarsening law fitted to it, and the arrest time.
//
// Frames: first `uniform_frames` at the data's own frame spacing (so the oscillation spectra,
// which need equal spacing, can read the prediction's start), then `geometric_frames` spaced
// geometrically to --until, so a prediction to 10,000 rotations stays a few hundred frames.
//
// /predictions/<model>/ holds the field in the layout of a run's /fields (z, rotations, t,
// c_small and the model's other output fields: angle, core_small), so the field analyses read
// it alike, plus band_count, the law and the arrest as attributes (docs/coupling.md).
#pragma once

#include "continuum/integrate.hpp"
#include "coupling/coarsening_law.hpp"
#include "coupling/fit_record.hpp"
#include "coupling/prediction_band.hpp"
#include "fields/coarsening.hpp"
#include "fields/run_fields.hpp"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace drumseg::coupling {

struct PredictionSchedule {
  double start = 0;  // rotations: the fit's end state
  double step = 0;   // the data's frame spacing (rotations)
  double until = 0;
  int uniform_frames = 256;
  int geometric_frames = 256;
};

// Output times after `start`, ending exactly at `until`: uniform, then geometric (never closer
// than `step`). Throws std::invalid_argument naming --until when until <= start.
std::vector<double> prediction_times(const PredictionSchedule& s);

struct Prediction {
  std::string model;
  double start_rotations = 0, until_rotations = 0;
  std::size_t uniform_frames = 0;  // leading frames (the start included) at one spacing
  double uniform_step = 0;
  fields::RunFields fields;        // c_small (and core_small where the model has it), start included
  std::vector<std::pair<std::string, std::vector<double>>> other_fields;  // angle, core_small, ...
  std::vector<int> band_count;     // fields::detect_band_frames' count per frame
  fields::Coarsening coarsening;   // arrest by docs/analysis.md's definition on the predicted field
  // Every coarsening law fitted to N(t) over the predicted frames after the start (at least
  // min_law_samples of them, else none), and the one of lowest AICc.
  LawComparison laws;
  LawFit law;
  continuum::Statistics statistics;
  double wall_seconds = 0;
  // False when forced from a fit whose dynamics the data did not determine: then `caveat` says why
  // and the output is an integration of the model at those values, not a forecast.
  bool forecast = true;
  std::string caveat;
  // With --draws: the prediction band from the fit's uncertainty and the run against it.
  std::optional<PredictionBand> band;
  std::optional<BandCoverage> coverage;
  std::vector<std::pair<std::string, BandCoverage>> against;  // --against: other runs' coverage
};

using PredictProgress = std::function<void(std::size_t frame, std::size_t frames, double rotations)>;

// The prediction at `times` (after fit.end_state_rotations); `mixed_small_fraction` is the run's
// (for the core threshold of later analyses). Throws std::invalid_argument on a record that
// does not fit its model, continuum::SolveError when the integration fails.
Prediction predict(const FitRecord& fit, const std::vector<double>& times, double mixed_small_fraction,
                   const continuum::SolverSettings& solver = {}, const PredictProgress& progress = {});

// /predictions/<model> (replaced). `seconds_per_rotation` converts rotations into /t.
void write_prediction(fields::h5::File& run, const Prediction& p, double seconds_per_rotation);
std::vector<std::string> predicted_models(const fields::h5::File& run);  // names under /predictions
// The predicted field as RunFields (for the analyses), with its uniform leading frame count.
fields::RunFields read_prediction_fields(const fields::h5::File& run, const std::string& model,
                                         std::size_t* uniform_frames = nullptr);

struct PredictRunOptions {
  std::string run;
  std::string model;
  double until = 10000;  // rotations
  int uniform_frames = 256, geometric_frames = 256;
  bool force = false;  // integrate a fit whose dynamics are not determined (labelled: not a forecast)
  // band.draws > 0: a prediction band from that many draws of the fit's uncertainty (0: none).
  BandSettings band{.draws = 0};
  std::vector<std::string> against;  // other runs of the scene (other seeds) checked against the band
};

// A prediction refused: the fit did not converge or did not determine every fitted parameter.
class PredictionRefused : public std::invalid_argument {
public:
  using std::invalid_argument::invalid_argument;
};

// `drumseg predict`: reads /fits/<model> and the run's frame spacing, predicts, writes
// /predictions/<model>. --until must lie beyond the data's end (std::invalid_argument naming it);
// PredictionRefused (with the reason) for a fit whose dynamics are not determined, unless forced.
Prediction predict_run(const PredictRunOptions& options, const PredictProgress& progress = {});

}  // namespace drumseg::coupling
