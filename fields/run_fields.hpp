// Reads a run file's fields into SpaceTimeFields, whoever wrote it (DESIGN.md, run-file layout):
// the small-grain concentration from /fields/c_small (continuum) or /fields/n_small (DEM), and
// the small-grain volume fraction of the radial core from /fields/core_small or from the DEM's
// core counts weighted by grain volumes.
#pragma once

#include "fields/bands.hpp"
#include "fields/h5.hpp"
#include "fields/noise_floor.hpp"
#include "fields/space_time.hpp"

#include <optional>

namespace drumseg::fields {

struct RunFields {
  SpaceTimeField small;                    // c_s(z, t), any positive scale
  std::optional<SpaceTimeField> core;      // small-grain volume fraction in the core, [0, 1]
  double mixed_small_fraction = 0.5;       // small-grain volume fraction of the whole mixture
  // A random mixture's slice counts (fields/noise_floor.hpp): DEM runs, which record both species'
  // counts; none for a continuum run, whose fields carry no counting noise.
  std::optional<MixtureNoise> noise;
};

RunFields read_run_fields(const h5::File& run);

// The bands of every frame: on counts with a noise model those that stand out from it and last
// (band_history.hpp's lasting_band_frames), otherwise every run about the mean (detect_band_frames).
std::vector<std::vector<Band>> band_frames(const RunFields& fields, const BandOptions& options);

}  // namespace drumseg::fields
