// How surprising the strongest line of a 2-D spectrum is, calibrated by surrogates
// (docs/analysis.md, "Significance"). Null hypothesis: the field's fluctuations are a stationary
// Gaussian process with a smooth spectrum, no spectral line. Each surrogate is such a field: at
// every bin a complex Gaussian coefficient (random phase, Rayleigh amplitude) whose variance is
// the data's continuum: its power's running median over 9 frequency rows, over the median's
// expectation for exponential bins (median_smoothed_power), transformed back (c2r), then
// detrended, tapered and analysed exactly like the data. The median keeps the spectrum's slope (a
// merging or a drift makes it red), so slow change is not mistaken for a line, and it ignores a
// line and its leakage (3 rows of 9): a running mean would lend every surrogate a share of a
// strong line's power, and at run C's noise the test then found a large slow oscillation 1 time
// in 10 however large (fields/oscillation_power.hpp). Keeping the data's own amplitudes and
// randomising only the phases would keep its periodogram, and so its line, unchanged: it cannot
// test a line.
// p = (1 + #surrogates whose strongest ratio >= the data's) / (1 + #surrogates).
#pragma once

#include "fields/spectrum_2d.hpp"

#include <cstdint>
#include <functional>

namespace drumseg::fields {

struct SignificanceOptions {
  int surrogates = 199;  // p resolves 1/200
  std::size_t smoothing_half_width = 4;  // a median of 9 rows
  std::uint64_t seed = 1;
  LineOptions line;
  // Stop drawing once this many surrogates reach the data's ratio (0: never). The p-value is then
  // a lower bound of the full one, enough to decide p > alpha when (1 + stop_after) / (1 +
  // surrogates) > alpha, at a fraction of the cost (fields/oscillation_power.hpp).
  int stop_after = 0;
};

struct Significance {
  int surrogates = 0;
  int drawn = 0;     // surrogates drawn: fewer than `surrogates` where stop_after ended the draw
  int exceeded = 0;  // surrogates at least as strong as the data
  double p_value = 1;
  double significance() const { return 1 - p_value; }
};

// progress(done, total) is called after each surrogate when given.
Significance line_significance(const Spectrum2D& data, const Line& line, const SignificanceOptions& options,
                               const std::function<void(int, int)>& progress = {});

}  // namespace drumseg::fields
