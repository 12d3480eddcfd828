// Band detection in one frame of c_s(z): a band is a maximal run of slices on one side of the
// frame's mean (the binary space-time plot's threshold): an S-band above it (rich in small grains),
// an L-band below. Runs narrower than BandOptions::min_width_slices are noise and are absorbed by
// their neighbours. Band edges are placed where the linearly interpolated profile crosses the mean,
// so positions and widths move continuously rather than by whole slices (the oscillation spectra
// need that); the outer edges of the first and last band are the end walls, 0 and l.
#pragma once

#include "fields/space_time.hpp"

#include <span>
#include <vector>

namespace drumseg::fields {

enum class BandKind { small, large };
inline char letter(BandKind k) { return k == BandKind::small ? 'S' : 'L'; }

struct Band {
  BandKind kind = BandKind::small;
  double lower = 0, upper = 0;              // edges (m)
  std::size_t first_slice = 0, last_slice = 0;  // inclusive slice range
  double position() const { return 0.5 * (lower + upper); }
  double width() const { return upper - lower; }
};

struct BandOptions {
  // Centred moving averages before thresholding. A DEM slice is about one large grain wide and
  // holds tens of grains, so single-slice, single-frame counts flicker by several grains; 3 x 3
  // averaging suppresses that flicker while keeping bands a few slices wide.
  int smooth_slices = 3;
  int smooth_frames = 3;
  int min_width_slices = 2;  // narrower runs are absorbed (a band is at least two slices wide)
};

// Bands of one (already smoothed) profile over slices centred at z, covering [0, length].
std::vector<Band> detect_bands(std::span<const double> profile, std::span<const double> z, double length,
                               int min_width_slices);

// The field smoothed as BandOptions says (moving averages truncated at the walls and the ends).
SpaceTimeField smoothed(const SpaceTimeField& c, const BandOptions& options);

// Bands of every frame of c (smoothed first).
std::vector<std::vector<Band>> detect_band_frames(const SpaceTimeField& c, const BandOptions& options);

}  // namespace drumseg::fields
