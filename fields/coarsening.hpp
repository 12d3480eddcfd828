// Coarsening: the band count N(t) and when it stops (docs/analysis.md, "Coarsening arrest").
//   last_change: the first frame after the last change of N (NaN rotations if N never changes);
//   plateau_start: the earliest frame from which Delta_seg stays within plateau_tolerance of its
//     final value (the mean over the last final_fraction of the frames) to the end;
//   arrest: the later of the two, both conditions hold from then on; `arrested` when that state
//     has lasted at least hold_fraction of the analysed time, otherwise the run ends still coarsening.
#pragma once

#include "fields/bands.hpp"

#include <vector>

namespace drumseg::fields {

struct CoarseningOptions {
  double plateau_tolerance = 0.05;  // absolute, in units of Delta_seg (0..1)
  double final_fraction = 0.1;
  double hold_fraction = 0.2;
};

struct Coarsening {
  std::vector<int> count, count_small, count_large;  // per frame
  double last_change_rotations = 0;                   // NaN when N never changes
  double plateau_start_rotations = 0;
  double arrest_rotations = 0;
  bool arrested = false;
  char left_wall = '?', right_wall = '?';  // kind of the band at each end wall, last frame; '-' if it has none
  double left_wall_small_share = 0, right_wall_small_share = 0;  // share of frames with an S-band there
};

Coarsening coarsening(const std::vector<std::vector<Band>>& frames, const std::vector<double>& rotations,
                      const std::vector<double>& delta_seg, const CoarseningOptions& options = {});

}  // namespace drumseg::fields
