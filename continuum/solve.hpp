// `drumseg solve`: integrate a model file and write a run file in the layout the DEM writes
// (/scene, /fields/{z,t,rotations,c_small,...}, /series/...), so the analyses read both alike.
// The run file is written to OUTPUT.tmp and renamed only when the integration succeeded: a
// failed or blown-up integration leaves no run file, never garbage written as data.
#pragma once

#include "continuum/model_file.hpp"
#include "fields/space_time.hpp"

#include <ostream>
#include <string>
#include <vector>

namespace drumseg::continuum {

struct SolveOptions {
  std::string model_path;
  std::string output;
  std::vector<std::string> overrides;
  bool overwrite = false;
  bool progress_on_terminal = false;
};

struct SolveSummary {
  std::string model;
  std::string method;
  int cells = 0;
  long frames = 0;
  double mass_drift = 0;  // max over frames of |mass - mass(0)| / mass(0), mass = integral of c_small dz
  Statistics statistics;
  double wall_seconds = 0;
  int band_count_final = 0;
  double delta_seg_final = 0;
};

SolveSummary solve_model_file(const SolveOptions& options, std::ostream& progress);

// The file's c_small on its frames (the initial state first), integrated in memory: for the tests
// and benches that analyse a model's field without a run file.
fields::SpaceTimeField solve_small_fraction(const ModelFile& file);

// Fraction of phi_amp by which c_small must depart from its mean before bands are counted.
inline constexpr double kBandContrast = 0.1;

}  // namespace drumseg::continuum
