// Bands of a continuum field: maximal runs of cells on one side of the field's mean. A cell
// within `dead_zone` of the mean (a fraction of the largest deviation) keeps the side of the run
// it is in, so that an interface that is still forming does not count as a band.
#pragma once

#include <span>

namespace drumseg::continuum {

// Cells closer to the mean than this fraction of the largest deviation do not start a band.
inline constexpr double kBandDeadZone = 0.1;

// A field whose largest deviation from its mean is below min_contrast has no bands yet.
int band_count(std::span<const double> c, double min_contrast = 0, double dead_zone = kBandDeadZone);

}  // namespace drumseg::continuum
