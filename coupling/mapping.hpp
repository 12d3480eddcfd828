// What a fit sees of a run (docs/coupling.md, Mapping): the small-grain volume fraction c of each
// slice and frame, the measured dynamic angle (rad) and core fraction where the run has them, the
// map c = phi_mid + phi_amp u onto the models' order parameter, the noise level of each field, and
// the model's starting profile at a window's start. The model grid is the slices (one cell per
// slice over [0, drum.length]); model time is the run's rotations.
#pragma once

#include "fields/h5.hpp"

#include <optional>
#include <string>
#include <vector>

namespace drumseg::coupling {

// One observed field, row-major [frames x cells]; NaN where a slice held nothing to measure.
struct ObservedField {
  std::string name;       // the model output it is compared with: c_small, angle or core_small
  std::vector<double> values;
  // Its noise level: frame_noise corrected for the frames' correlation, noise_from_differences.
  double noise = 0;
  // Per entry [frames x cells], the standard deviation of a random mixture at the slice's counts
  // (fields::slice_variance); empty where the run has no counts (the level `noise` everywhere).
  std::vector<double> sigma;
  // With `sigma`: each entry's solid volume in small-grain volumes and the large grain's volume in
  // the same unit, from which the fit recomputes sigma at its model's c (fields::volume_fraction_variance).
  std::vector<double> volume;
  double volume_ratio = 0;
  // Lag-1 correlation of the noise of successive frames (correlation_from_differences).
  double correlation = 0;
  double sigma_at(std::size_t entry) const { return sigma.empty() ? noise : sigma[entry]; }
};

struct Observations {
  int cells = 0;
  double length = 0;                    // m
  std::vector<double> rotations;        // frame times
  ObservedField small;                  // c_small
  std::optional<ObservedField> angle;   // /fields/angle (rad)
  std::optional<ObservedField> core;    // small-grain fraction of the radial core
  double phi_mid = 0.5, phi_amp = 0.5;  // c = phi_mid + phi_amp u
  double angle_unit = 1;                // rad per unit of a model's angle theta
  // The rotation from which a default window starts (radial segregation settled), see Mapping.
  double settled_rotations = 0;
  int frames() const { return static_cast<int>(rotations.size()); }
};

// Reads the run's fields; phi_mid, phi_amp from the run (see docs/coupling.md) unless given.
// Throws std::invalid_argument naming the file or dataset.
Observations read_observations(const fields::h5::File& run, std::optional<double> phi_mid = {},
                               std::optional<double> phi_amp = {});

// Noise level of a field: the standard deviation of frame-to-frame differences over sqrt(2), i.e.
// the noise of one frame if the noise of successive frames is independent and the signal changes
// little from frame to frame; NaNs are skipped.
double frame_noise(const std::vector<double>& values, int cells);

// The lag-1 correlation rho of a field's noise from its frame-to-frame differences, free of any
// model: for noise correlated like AR(1) under a signal that changes little between frames, the
// differences' own lag-1 correlation is -(1 - rho) / 2, so rho = 1 + 2 corr(d_t, d_t-1); clamped
// to [0, kMaxCorrelation]. Their variance is 2 sigma^2 (1 - rho): the noise level is then
// frame_noise / sqrt(1 - rho).
double correlation_from_differences(const std::vector<double>& values, int cells);
inline constexpr double kMaxCorrelation = 0.98;

// Sets f.correlation and f.noise from its values.
void set_noise(ObservedField& f, int cells);

// The profile of `values` at rotation t0: per cell, the straight line fitted by least squares to
// the frames within `half_width` rotations of t0 (at least 3 frames), evaluated at t0.
std::vector<double> start_profile(const Observations& obs, const std::vector<double>& values, double t0,
                                  double half_width);

}  // namespace drumseg::coupling
