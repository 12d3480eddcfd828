// Observers: what the run file records of the particles, every output.sample_interval.
//
// Slices are equal axial bins over [0, l]. A slice's bed cross-section is taken from its own
// grains and its two neighbours' (volume weighted): its centroid and covariance define an
// ellipse, and the slice's radial core is its grains of smallest Mahalanobis distance from that
// centroid holding output.core_fraction of the slice's solid volume; the shell is the rest. The
// definition is unchanged by a rigid motion of one slice's bed, so a bed tilted or shifted
// differently along the drum (caps, bands of other packing) has each slice's core where its own
// bed puts it. The dynamic angle of repose of a slice is the inclination of the principal axis
// of its grains' cross-section, which for a bed less than half full runs parallel to the free
// surface; it is positive when the surface rises in the direction the drum's bottom moves.
#pragma once

#include "dem/engine.hpp"

#include <cstdint>
#include <vector>

namespace drumseg::dem {

struct SliceFrame {
  std::vector<std::int32_t> n_small, n_large;            // per slice
  std::vector<std::int32_t> n_small_core, n_large_core;  // inside the radial core
  std::vector<std::int32_t> n_small_shell, n_large_shell;
  std::vector<double> angle;  // rad; NaN for a slice with fewer than 3 grains
};

struct BedSummary {
  double kinetic = 0;       // J, translational + rotational
  double rsi = 0;           // (<d>_L - <d>_S) / <d>, d = distance from the centroid of the grain's slice section
  double com_angle = 0;     // rad, the bed's centre of mass about the axis, from straight down
  double core_small = 0;    // small grains' share of the core's solid volume (mixed: volume_ratio/(1+volume_ratio))
  double shell_small = 0;   // and of the shell's
};

struct Observation {
  SliceFrame slices;
  BedSummary bed;
};

Observation observe(const Particles& p, int slices, double length, double core_fraction,
                    double omega);

// Slice index of an axial position (periodic positions are wrapped first).
int slice_of(double z, int slices, double length);

}  // namespace drumseg::dem
