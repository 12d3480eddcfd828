// The radial core of small grains inside each L-band, from the core field (the small-grain volume
// fraction of each slice's core region; NaN where a slice's core holds no grain). Per L-band and
// frame: the mean over the band's slices, and the minimum over its central part (the slices whose
// centres lie in the middle half of the band, or the one nearest its centre), of the core field
// averaged over `smooth_frames` frames: the paper's claim is about the communication line through
// the core, which breaks at its thinnest point. An L-band "has a core" while its mean exceeds the
// threshold (by default the mixture's small-grain volume fraction: a core richer in small grains
// than the mixture); its core is lost at the first frame from which the minimum stays at or below
// the threshold for the rest of the band's life (mean_loss_rotations: the same from the mean). The
// overall loss time is the first frame from which no L-band's minimum exceeds the threshold, to the
// end of the run.
#pragma once

#include "fields/band_history.hpp"
#include "fields/space_time.hpp"

#include <vector>

namespace drumseg::fields {

struct BandCore {
  int track = 0;
  std::vector<double> rotations, fraction, minimum;  // over the band's life: mean and central minimum
  bool had_core = false;
  double loss_rotations = 0;       // from the minimum; NaN when it never had one or kept it to the end
  double mean_loss_rotations = 0;  // the same from the mean
};

struct CoreSummary {
  double threshold = 0;
  std::vector<BandCore> bands;    // one per L-band track
  double loss_rotations = 0;      // NaN when some L-band's core is still whole at the end
  bool any_core = false;          // some L-band had a core (its mean above the threshold) at some frame
  bool any_whole = false;         // some L-band's central minimum was above it at some frame; if none
                                  // ever was, loss_rotations is the record's first frame
  // The largest central minimum of any L-band in any frame (NaN: no L-band): the strongest the
  // line through the core ever was at its thinnest point, an upper bound where no core is whole.
  double strongest_minimum = 0;
};

CoreSummary radial_core(const std::vector<std::vector<Band>>& frames, const BandHistory& history,
                        const SpaceTimeField& core, double threshold, int smooth_frames = 3);

}  // namespace drumseg::fields
