// The radial core of small grains inside each L-band: the mean over the band's slices of the
// small-grain volume fraction of the core region (slices with an empty core are skipped). An L-band "has a core" while that fraction exceeds the
// threshold (by default the mixture's small-grain volume fraction: a core richer in small grains
// than the mixture); its core is lost at the first frame from which the fraction stays below the
// threshold for the rest of the band's life. The overall loss time is the first frame from which
// no L-band has a core, to the end of the run.
#pragma once

#include "fields/band_history.hpp"
#include "fields/space_time.hpp"

#include <vector>

namespace drumseg::fields {

struct BandCore {
  int track = 0;
  std::vector<double> rotations, fraction;  // over the band's life
  bool had_core = false;
  double loss_rotations = 0;  // NaN when it never had one or kept it to the end
};

struct CoreSummary {
  double threshold = 0;
  std::vector<BandCore> bands;    // one per L-band track
  double loss_rotations = 0;      // NaN when some L-band still has a core at the end
  bool any_core = false;          // some L-band had a core at some frame
};

CoreSummary radial_core(const std::vector<std::vector<Band>>& frames, const BandHistory& history,
                        const SpaceTimeField& core, double threshold);

}  // namespace drumseg::fields
