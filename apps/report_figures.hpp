// The report's figures (paper style: black ink on white, axes in cm and rotations), each drawn
// from a RunAnalysis into one PNG through PLplot.
#pragma once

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

}  // namespace drumseg::apps
