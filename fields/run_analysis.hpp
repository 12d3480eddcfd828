// Every measure of docs/analysis.md on one run file, read-only: what `drumseg report` shows.
#pragma once

#include "fields/band_history.hpp"
#include "fields/coarsening.hpp"
#include "fields/grain_tracking.hpp"
#include "fields/oscillation.hpp"
#include "fields/radial_core.hpp"
#include "fields/run_fields.hpp"
#include "fields/segregation_series.hpp"

#include <functional>
#include <limits>
#include <optional>

namespace drumseg::fields {

struct RunAnalysisOptions {
  OscillationOptions oscillation;
  CoarseningOptions coarsening;
  // Rotation of the snapshot whose bands define the grains' origin; NaN: the scene's
  // output.label_time when it is positive, else among the snapshots taken once Delta_seg has
  // reached half its final value (bands have formed), the earliest with the most L-bands (before
  // mergings have removed any).
  double origin_rotations = std::numeric_limits<double>::quiet_NaN();
  // Core threshold; NaN: the mixture's small-grain volume fraction.
  double core_threshold = std::numeric_limits<double>::quiet_NaN();
  // The spectral window, instead of oscillation.from and .to: from the first frame in which a band
  // stands out to the last before the first merging (the paper's run C "prior merging", its fig.
  // 4b), where the bands oscillate about a fixed pattern rather than coarsen.
  bool before_merging = false;
};

struct RunAnalysis {
  RunFields fields;
  SegregationSeries segregation;
  // A random mixture's Delta_seg at the run's own slice contents (DEM runs; fields/noise_floor.hpp).
  std::optional<SegregationFloor> floor;
  std::vector<std::vector<Band>> bands;  // per frame; on DEM counts, those that stand out from the noise and last
  BandHistory history;
  Coarsening coarsening;
  std::optional<CoreSummary> core;
  Oscillation oscillation;
  // How the spectral window was chosen: "as asked", "before the first merging", or why the whole
  // run was taken instead (no band, or too few frames before the merging).
  std::string window_rule = "as asked";
  std::vector<Snapshot> snapshots;
  std::vector<std::size_t> snapshot_frame;  // the field frame nearest each snapshot
  std::optional<Tracking> tracking;        // large grains by L-band
  std::optional<Tracking> small_tracking;  // small grains by S-band
  std::size_t origin_snapshot = 0;
};

RunAnalysis analyse_run(const h5::File& run, const RunAnalysisOptions& options,
                        const std::function<void(int, int)>& progress = {});

}  // namespace drumseg::fields
