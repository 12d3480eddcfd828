// The AIC margin `select` requires of a model over the frozen baseline, calibrated offline by
// parametric bootstrap per (cells, frames, noise): bench/selection_margin.cpp wrote the table
// (coupling/selection_margin_table.inc) with the command in its header (docs/coupling.md, Selection).
#pragma once

#include <string>

namespace drumseg::coupling {

// The false-selection rate the table's margins are calibrated to: at most this fraction of the
// bootstrap's fields without dynamics leave the baseline.
inline constexpr double kFalseSelectionRate = 0.05;

// One grid point of the bootstrap: the window's fitted frames, the noise of one slice in units of
// the band amplitude (ObservedField::noise / phi_amp), the margin, and of `replicas` null fields
// how many exceeded that margin and how many the former fixed margin of 10.
struct MarginEntry {
  int cells;
  int frames;
  double noise_u;
  double margin;
  int replicas;
  int exceeding;
  int exceeding_10;
};

struct CalibratedMargin {
  double margin = 0;
  MarginEntry entry{};  // the grid point it is taken from
  bool inside = false;  // the case lies within the table's range of every key
  std::string source;   // one line: where the margin comes from
};

// The nearest grid point in (log cells, log frames, log noise) inside the table's range; outside
// it, the largest margin of the table (the calibration does not reach there: the most cautious).
CalibratedMargin calibrated_margin(int cells, int frames, double noise_u);

}  // namespace drumseg::coupling
