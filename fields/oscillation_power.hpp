// The power of the 2-D-spectrum line test (line_significance, `drumseg spectrum`): how often it
// finds a band oscillation of a given amplitude in a window of a given length at a DEM run's noise
// (docs/analysis.md, "Spectra"). The field is the small-grain volume fraction c(z, t) of bands
// S L S L S (S at the walls and the middle), c0(z) = 1/2 + 0.3 cos(4 pi z / l), whose edges move as
// the paper describes run C's: each L-band's position oscillates at constant width, the two
// L-bands in antiphase, so that the S-bands' widths oscillate:
//   c(z, t) = c0(z - s(z) d sin(2 pi t / T)) + e(z, t),  s = +1 for z < l/2, -1 beyond,
// d the displacement amplitude of a band edge (m). The noise e is in each slice AR(1) from frame
// to frame (lag-1 correlation rho) with the random-mixture variance of that slice's grains
// (slice_variance), independent across slices. A slice holds the grains of a mixed slice of the run
// by volume, split between the species as c0 says.
#pragma once

#include "fields/line_significance.hpp"
#include "fields/space_time.hpp"

#include <cstdint>

namespace drumseg::fields {

struct PowerScenario {
  std::size_t slices = 83;  // run C: length / small diameter
  double length = 0.40;     // m
  double n_small = 11600, n_large = 1450;
  double radius_ratio = 2;  // large / small
  double step = 0.1;        // rotations between frames
  double window = 60;       // rotations analysed
  double rho = 0.9;         // lag-1 autocorrelation of the noise at `step`
  double period = 5;        // rotations
};

// One realisation; amplitude = d, the band edges' displacement amplitude (m).
SpaceTimeField oscillating_field(const PowerScenario& s, double amplitude, std::uint64_t seed);

struct Detection {
  int trials = 0, detected = 0;
  double probability() const { return trials > 0 ? static_cast<double>(detected) / trials : 0; }
};

// The share of `trials` realisations in which the strongest line has p <= alpha, each with its own
// noise seed and surrogate seed.
Detection detection_probability(const PowerScenario& s, double amplitude, int trials, double alpha,
                                const SignificanceOptions& options, std::uint64_t seed);

}  // namespace drumseg::fields
