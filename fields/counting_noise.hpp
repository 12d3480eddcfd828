// A DEM run's counting noise laid over a noise-free field (a continuum model's c_small), so that a
// model is judged by the analysis as the DEM's own fields are: in each slice the random-mixture
// variance of the small-grain volume fraction at that slice's solid volume (slice_noise.hpp, the model
// the analysis and the fits use), AR(1) from frame to frame, independent across slices.
#pragma once

#include "fields/h5.hpp"
#include "fields/space_time.hpp"

#include <cstdint>
#include <vector>

namespace drumseg::fields {

// Each slice's solid volume n_S + volume_ratio n_L (in small-grain volumes), its mean over the frames
// of a DEM run file's /fields/n_small and /fields/n_large.
std::vector<double> slice_volumes(const h5::File& run, double volume_ratio);

struct CountingNoise {
  std::vector<double> volumes;  // per slice; a field with another number of slices gets their mean
  double volume_ratio = 8;      // v_L / v_S
  double rho = 0.9;             // lag-1 autocorrelation over `rho_step` rotations
  double rho_step = 0.1;
  std::uint64_t seed = 1;
  double scale = 1;             // the noise's sd in units of the random mixture's (a fit's residual scale)
};

// c (volume fractions) plus the noise; the variance is taken at c clamped to [0, 1]. Frames must be
// equally spaced; the lag-1 correlation at their spacing dt is rho^(dt / rho_step) (any spacing,
// and a single frame, with rho = 0).
SpaceTimeField with_counting_noise(const SpaceTimeField& c, const CountingNoise& noise);

}  // namespace drumseg::fields
