// Prediction bands (`drumseg predict --draws N`): what a fit's uncertainty allows of the future, in
// the quantities the DEM is judged by. Each draw takes the fitted variables (the model parameters in
// x and the start profile) from the Gaussian of the fit's joint covariance (FitRecord::x_covariance,
// the Laplace approximation of the likelihood at the estimate), integrates the model from the fit's
// start over the run's own frames and on to --until, adds the run's counting noise at the model's c
// (the fit's noise model: the random-mixture sigma at each slice's solid volume, times the fit's
// residual scale, correlated from frame to frame as the fit found), turns it into slice counts and
// runs the DEM's own analysis on them: band count N(t), Delta_seg(t), band history. The band of a
// quantity is the central `level` of the draws, frame by frame; the first merging after the fit's
// data is summarised by its time interval and side. Beside the run's own frames the DEM's values
// are checked against the bands: the fraction of frames inside and whether its merging is covered.
#pragma once

#include "coupling/fit_record.hpp"
#include "coupling/mapping.hpp"
#include "fields/run_fields.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace drumseg::coupling {

struct BandSettings {
  int draws = 200;
  double level = 0.9;       // the central fraction of the draws a band holds
  std::uint64_t seed = 1;   // of the draws and the noise
};

// The first merging of band tracks after the fit's data (the record's holdout end), in one draw or
// in the DEM: its time (NaN: none by the horizon) and where the merged band stands (m).
struct FirstMerging {
  double rotations = 0;
  double position = 0;
};

struct PredictionBand {
  double level = 0.9;
  int draws = 0, failed = 0;     // draws used; integrations that failed (left out)
  int redrawn = 0;               // draws outside a parameter's domain (chi^2 or 1 / rate <= 0), drawn again
  double after_rotations = 0;    // where the fit's data end: what follows is predicted
  std::vector<double> rotations; // the run's frames from the fit's start, then the prediction's beyond
  std::size_t run_frames = 0;    // how many of `rotations` are the run's
  std::size_t cells = 0;         // slices of the run (and cells of the model)
  // Per frame: the draws' quantiles (1 - level) / 2, 1/2, (1 + level) / 2.
  std::vector<double> count_low, count_median, count_high;
  std::vector<double> delta_low, delta_median, delta_high;
  std::vector<FirstMerging> mergings;  // per draw
  // The first merging's central interval over the draws, "none by the horizon" counting as later
  // than every time (so `high` is +inf when more than (1 - level) / 2 of the draws have none).
  double merging_low = 0, merging_median = 0, merging_high = 0;
  double merging_fraction = 0;   // draws with a merging by the horizon
  double left_fraction = 0;      // of those, merging in the drum's left half
};

// What the DEM did after the fit's data, against the band.
struct BandCoverage {
  std::size_t frames = 0;              // the run's frames after the fit's data
  std::size_t count_inside = 0, delta_inside = 0;
  FirstMerging merging;                // the DEM's (NaN time: none by the run's end)
  bool merging_covered = false;        // inside [merging_low, merging_high] (none: when merging_high is +inf)
  bool side_agrees = false;            // the DEM's side is the majority of the merging draws'
};

// Throws std::invalid_argument where the record cannot give a band: no joint covariance (a record
// written before it was kept) or one whose size is not its parameters' and cells'.
void require_band_record(const FitRecord& fit);

// Throws std::invalid_argument for a record without its joint covariance (written before it was
// kept) or whose sizes disagree with its model, and for settings out of range (naming the option).
PredictionBand prediction_band(const FitRecord& fit, const Observations& obs, const fields::RunFields& data,
                               const std::vector<double>& beyond, const BandSettings& settings);

// `data`: the fitted run, or another run of the scene (another seed) on the same frames (to its own
// end, if shorter); std::invalid_argument if its frames are not the band's.
BandCoverage band_coverage(const PredictionBand& band, const fields::RunFields& data);

void write_band(fields::h5::File& run, const std::string& model, const PredictionBand& band, const BandCoverage& coverage);

}  // namespace drumseg::coupling
