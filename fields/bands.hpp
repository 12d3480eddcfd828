// Band detection in one frame of c_s(z): a band is a maximal run of slices on one side of the
// frame's mean (the binary space-time plot's threshold): an S-band above it (rich in small grains),
// an L-band below. Runs narrower than BandOptions::min_width_slices are noise and are absorbed by
// their neighbours. Band edges are placed where the linearly interpolated profile crosses the mean,
// so positions and widths move continuously rather than by whole slices (the oscillation spectra
// need that); the outer edges of the first and last band are the end walls, 0 and l.
//
// On counts with noise (a DEM run), a run must also stand out from what a random mixture's counts
// give (fields/noise_floor.hpp): its significance is |sum over its slices of (n - mean)| divided by
// the random mixture's standard deviation of that sum; runs below BandOptions::min_significance are
// absorbed as narrow ones are, least significant first, and a profile with no such run has no
// bands at all (a mixed bed). band_history.hpp's lasting_band_frames adds hysteresis and a lifetime.
#pragma once

#include "fields/space_time.hpp"

#include <limits>
#include <span>
#include <vector>

namespace drumseg::fields {

enum class BandKind { small, large };
inline char letter(BandKind k) { return k == BandKind::small ? 'S' : 'L'; }

struct Band {
  BandKind kind = BandKind::small;
  double lower = 0, upper = 0;              // edges (m)
  std::size_t first_slice = 0, last_slice = 0;  // inclusive slice range
  // |sum of the run's deviations from the mean| / its random-mixture sd; infinite without a noise model.
  double significance = std::numeric_limits<double>::infinity();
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
  // With a noise model only. A run's significance is a z-score under the random mixture. On null
  // fields at run B's counts, white or correlated from frame to frame (rho 0.9, 0.99 at 0.1-rotation
  // frames), no band survives from 2 up, and 1.5 already gives 0.1-0.3 false events per rotation;
  // 5 leaves a margin for noise the model misses, while a band 30 % off the mean over 9 slices of
  // run B's counts (z about 7) is found in over 90 % of frames (tests/fields/test_band_events.cpp).
  double min_significance = 5.0;
  double keep_significance = 3.0;  // what a band already there needs to go on (RunNoise)
  // A change of the bands undone within this many rotations is noise (band_history.hpp).
  double min_life_rotations = 2.0;
};

// A run's noise: the profile's values before smoothing along z (the sums), their random-mixture
// standard deviations, and the kind of band each slice lay in in the frame before (0 none, 1 S,
// 2 L): a run over a band of its kind continues it and needs only keep_significance, a new one
// min_significance, a hysteresis that keeps a band through a noisy frame. Empty `previous`: none.
struct RunNoise {
  std::span<const double> values, sd;
  double min_significance = 5.0, keep_significance = 3.0;
  std::span<const signed char> previous;
};

// Bands of one (already smoothed) profile over slices centred at z, covering [0, length].
std::vector<Band> detect_bands(std::span<const double> profile, std::span<const double> z, double length,
                               int min_width_slices, const RunNoise* noise = nullptr);

// The field smoothed as BandOptions says (moving averages truncated at the walls and the ends).
SpaceTimeField smoothed(const SpaceTimeField& c, const BandOptions& options);

// Bands of every frame of c (smoothed first).
std::vector<std::vector<Band>> detect_band_frames(const SpaceTimeField& c, const BandOptions& options);

}  // namespace drumseg::fields
