// How surprising the strongest line of a 2-D spectrum is, calibrated by surrogates
// (docs/analysis.md, "Significance"). Null hypothesis: the field's fluctuations are a stationary
// Gaussian process with a smooth spectrum, no spectral line. Each surrogate is such a field: at
// every bin a complex Gaussian coefficient (random phase, Rayleigh amplitude) whose variance is
// the data's power smoothed over 5 frequency rows (smoothed_power), transformed back (c2r), then
// detrended, tapered and analysed exactly like the data. The smoothing keeps the spectrum's slope
// (a merging or a drift makes it red), so slow change is not mistaken for a line; it spreads a
// real line over 5 rows, which lowers the surrogates' ratio there only by that factor. Keeping the data's own amplitudes and randomising only the
// phases would keep its periodogram, and so its line, unchanged: it cannot test a line.
// p = (1 + #surrogates whose strongest ratio >= the data's) / (1 + #surrogates).
#pragma once

#include "fields/spectrum_2d.hpp"

#include <cstdint>
#include <functional>

namespace drumseg::fields {

struct SignificanceOptions {
  int surrogates = 199;  // p resolves 1/200
  std::size_t smoothing_half_width = 2;
  std::uint64_t seed = 1;
  LineOptions line;
};

struct Significance {
  int surrogates = 0;
  int exceeded = 0;  // surrogates at least as strong as the data
  double p_value = 1;
  double significance() const { return 1 - p_value; }
};

// progress(done, total) is called after each surrogate when given.
Significance line_significance(const Spectrum2D& data, const Line& line, const SignificanceOptions& options,
                               const std::function<void(int, int)>& progress = {});

}  // namespace drumseg::fields
