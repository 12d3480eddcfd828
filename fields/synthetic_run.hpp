// A synthetic run file with known bands, for tests and for trying the analysis without a DEM run
// (docs/analysis.md, "Synthetic run"). Layout S L S L S along [0, l] with tanh interfaces one
// slice wide; the middle S-band shrinks linearly to nothing at merge_rotations, when the two
// L-bands merge (S L S after). With `oscillating`, the outer S-bands' widths oscillate in
// antiphase (left + a sin, right - a sin, period `period_rotations`), which moves the L-bands'
// outer edges and makes Delta_left and Delta_right oscillate out of phase. The small-grain
// fraction of the core inside the L-bands falls linearly from core_start to core_end.
#pragma once

#include "fields/h5.hpp"

#include <cstdint>
#include <string>

namespace drumseg::fields {

struct SyntheticRun {
  double length = 0.4, radius = 0.1;  // m
  int slices = 40;
  double rotations = 30, sample_interval = 0.1;
  double merge_rotations = 15;
  bool oscillating = true;
  double period_rotations = 2.5;
  double amplitude = 0.03;            // of the outer S-bands' widths, fraction of l
  double core_start = 0.8, core_end = 0.2;
  double noise = 1.0;                 // standard deviation of the grain counts' noise
  double small_per_slice = 60;        // small grains in an S-band slice
  bool counts = true;                 // DEM layout (counts, core counts); else /fields/c_small, core_small
  double snapshot_interval = 5;       // rotations; 0 writes no snapshots
  int large_grains = 300, small_grains = 1200;
  std::uint64_t seed = 1;
};

void write_synthetic_run(const std::string& path, const SyntheticRun& s);

}  // namespace drumseg::fields
