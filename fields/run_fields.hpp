// Reads a run file's fields into SpaceTimeFields, whoever wrote it (DESIGN.md, run-file layout):
// the small-grain concentration from /fields/c_small (continuum) or /fields/n_small (DEM), and
// the small-grain volume fraction of the radial core from /fields/core_small or from the DEM's
// core counts weighted by grain volumes.
#pragma once

#include "fields/h5.hpp"
#include "fields/space_time.hpp"

#include <optional>

namespace drumseg::fields {

struct RunFields {
  SpaceTimeField small;                    // c_s(z, t), any positive scale
  std::optional<SpaceTimeField> core;      // small-grain volume fraction in the core, [0, 1]
  double mixed_small_fraction = 0.5;       // small-grain volume fraction of the whole mixture
};

RunFields read_run_fields(const h5::File& run);

}  // namespace drumseg::fields
