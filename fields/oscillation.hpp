// Band oscillations of a run (paper, "Oscillations"; docs/analysis.md): the 2-D spectrum's
// strongest line and its significance, the 1-D spectra of Delta_left and Delta_right with their
// period and cross-spectral phase, and for each band kind whether its position or its width
// oscillates at the line's frequency.
#pragma once

#include "fields/bands.hpp"
#include "fields/h5.hpp"
#include "fields/line_significance.hpp"
#include "fields/spectrum_1d.hpp"
#include "fields/spectrum_2d.hpp"

#include <functional>
#include <limits>
#include <string>

namespace drumseg::fields {

// Fewer frames than this give no frequency resolution beyond the excluded bins near omega = 0.
inline constexpr std::size_t min_oscillation_frames = 16;

struct OscillationOptions {
  double from = -std::numeric_limits<double>::infinity();  // rotations
  double to = std::numeric_limits<double>::infinity();
  double alpha = 0.01;  // a line is significant when p <= alpha: the false-positive rate
  SignificanceOptions significance;
  BandOptions bands;
  double min_track_share = 0.5;  // band tracks shorter than this share of the window are skipped
  // The band of frequencies (per rotation) whose rms of Delta_left and Delta_right measures the
  // bands' motion whether or not it makes a line: periods of 1.4 to 5 rotations, where run C seed 1's
  // partial spectra hold their excess over run B's (docs/analysis.md, Spectra).
  double band_from = 0.2, band_to = 0.7;
};

struct KindOscillation {
  int tracks = 0;                 // tracks long enough to analyse
  double position_amplitude = 0;  // m, mean over tracks, at the line's frequency
  double width_amplitude = 0;
  std::string oscillates = "none";  // "position", "width" or "none" (no significant line or no track)
};

struct Oscillation {
  double from_rotations = 0, to_rotations = 0, step_rotations = 0;
  Spectrum2D spectrum;
  Line line;
  Significance significance;
  double alpha = 0;
  bool oscillating = false;
  double period_rotations = 0;  // 1 / |line frequency|
  Spectrum1D left, right;       // of Delta_left and Delta_right
  std::size_t partial_bin = 0;  // the bin the phase is read at: the line's, or the partials' own peak
  double period_partials_rotations = 0;
  double phase_left_right_rad = 0;
  double band_from = 0, band_to = 0;            // per rotation
  double band_rms_left = 0, band_rms_right = 0;  // of Delta_left and Delta_right in that band
  KindOscillation small, large;
};

Oscillation analyse_oscillation(const SpaceTimeField& c, const OscillationOptions& options,
                                const std::function<void(int, int)>& progress = {});

// /spectra/...: the 2-D power, its axes, the partials' spectra and every finding as attributes.
void write_spectra(h5::File& run, const Oscillation& o);

// The findings as one JSON object (the keys of `drumseg spectrum --json`).
std::string oscillation_json(const Oscillation& o);

}  // namespace drumseg::fields
