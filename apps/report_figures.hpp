// The report's figures (paper style: black ink on white, axes in cm and rotations), each drawn
// from a RunAnalysis into one PNG through PLplot.
#pragma once

#include "coupling/fit_record.hpp"
#include "coupling/predict.hpp"
#include "fields/run_analysis.hpp"

#include <string>

namespace drumseg::apps {

void plot_binary_space_time(const fields::RunAnalysis& a, const std::string& png);  // paper fig. 1a
void plot_grey_space_time(const fields::RunAnalysis& a, const std::string& png);    // fig. 3
void plot_segregation(const fields::RunAnalysis& a, const std::string& png);        // figs. 2, 4
void plot_power_spectrum(const fields::RunAnalysis& a, const std::string& png);     // 2-D, line marked
void plot_partial_spectra(const fields::RunAnalysis& a, const std::string& png);    // 1-D of Delta_left/right
void plot_band_count(const fields::RunAnalysis& a, const std::string& png);         // N(t), arrest
void plot_core_fraction(const fields::RunAnalysis& a, const std::string& png);      // needs a core field
void plot_drum_snapshot(const fields::RunAnalysis& a, const std::string& png);      // fig. 1b, last snapshot
void plot_large_by_origin(const fields::RunAnalysis& a, const std::string& png);    // fig. 5a, needs tracking

// A fit: the DEM field the model saw, the model's field and the residual, side by side over the
// fit window (needs the record's observed, fitted_field and residual).
void plot_fit(const coupling::FitRecord& fit, const std::string& png);
// Predicted band counts N(t) on a log time axis, each with its coarsening law (dashed), and the
// DEM's own N(t).
struct PredictedCount {
  std::string model;
  std::vector<double> rotations, count;
  coupling::LawFit law;
  double arrest_rotations = 0;
  bool arrested = false;
  bool forecast = true;  // false: integrated from a fit that did not determine its dynamics (--force)
  // The prediction band of N (predict --draws), from the fit's start; empty when none was drawn.
  std::vector<double> band_rotations, band_low, band_high;
  double band_level = 0;
};
void plot_prediction(const fields::RunAnalysis& a, const std::vector<PredictedCount>& predictions, const std::string& png);

}  // namespace drumseg::apps
