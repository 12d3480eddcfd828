// The particle-vs-continuum table (`drumseg compare`): the same field analyses (bands, events,
// coarsening arrest, radial core, oscillation spectra; docs/analysis.md) with the same options
// on the DEM's /fields and on each model's picture, one column each:
//   - the model over the DEM's time (band birth, mergings in the fit window): the fit record's
//     fitted_field, the model integrated over the fit window on the DEM's frames;
//   - the model beyond the DEM (mergings, arrest, core loss, final count, period): /predictions/<model>,
//     its oscillation read on the prediction's uniform leading frames.
// A quantity a picture cannot give is "n/a" with the reason, never a number standing in for it.
#pragma once

#include "fields/band_history.hpp"
#include "fields/coarsening.hpp"
#include "fields/oscillation.hpp"
#include "fields/radial_core.hpp"
#include "fields/run_fields.hpp"
#include "fields/segregation_series.hpp"

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace drumseg::coupling {

struct CompareOptions {
  fields::OscillationOptions oscillation;  // its band options serve the band analyses too
  fields::CoarseningOptions coarsening;
  double core_threshold = std::numeric_limits<double>::quiet_NaN();  // NaN: the mixture's fraction
};

// One field's analyses, as fields::analyse_run does them, without snapshots and tracking.
struct FieldAnalysis {
  fields::SegregationSeries segregation;
  std::vector<std::vector<fields::Band>> bands;
  fields::BandHistory history;
  fields::Coarsening coarsening;
  std::optional<fields::CoreSummary> core;
  std::optional<fields::Oscillation> oscillation;
  std::string no_oscillation;  // why there is none
};

// `oscillation_frames`: the leading frames that are equally spaced (all when 0).
FieldAnalysis analyse_field(const fields::RunFields& f, const CompareOptions& options, std::size_t oscillation_frames = 0);

// Bands are born when Delta_seg first reaches half its final value over the field (before that
// the bands of a frame are the noise of a mixed bed; the rule that picks the tracking origin) and
// some band stands out from the counting noise; none when no frame has a band.
std::optional<std::size_t> birth_frame(const FieldAnalysis& a);

struct Cell {
  bool available = false;
  std::vector<double> numbers;  // the value, or a list (merging times); empty when n/a
  std::string text;             // as shown: the number(s), or "n/a (reason)"
};

struct CompareRow {
  std::string quantity, unit;
  std::vector<Cell> cells;  // one per column
};

struct CompareTable {
  std::vector<std::string> columns;  // "particle (DEM)", then each predicted model
  std::vector<CompareRow> rows;
  std::string markdown() const;
  std::string text() const;  // fixed-width, for the terminal
  std::string json() const;
};

// The table for the run file: the particle column and one column per /predictions/<model>.
CompareTable compare_run(const fields::h5::File& run, const CompareOptions& options = {},
                         const std::function<void(const std::string&)>& progress = {});

}  // namespace drumseg::coupling
