// The space-time field c(z, t) of a run: one row per frame (time), one column per axial slice.
// Everything in fields/ that reads bands, spectra or segregation works on this one type, so a DEM
// run (grain counts) and a continuum run (concentrations) are analysed by the same code.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace drumseg::fields {

struct SpaceTimeField {
  std::vector<double> z;          // slice centres (m), n_z
  std::vector<double> rotations;  // frame times (drum rotations), n_t
  std::vector<double> values;     // row-major [n_t x n_z]
  double length = 0;              // drum length (m): the slices cover [0, length]

  std::size_t n_t() const { return rotations.size(); }
  std::size_t n_z() const { return z.size(); }
  double at(std::size_t frame, std::size_t slice) const { return values[frame * n_z() + slice]; }
  std::span<const double> row(std::size_t frame) const {
    return std::span<const double>(values).subspan(frame * n_z(), n_z());
  }
  // Throws std::invalid_argument naming `what` if the sizes disagree or the field is empty.
  void check(const char* what) const;
};

// Frames with from <= rotations <= to (inclusive), all slices.
SpaceTimeField frames_between(const SpaceTimeField& f, double from, double to);

// The paper's binary space-time plot (fig. 1a): 1 where a slice holds more small grains than
// the frame's average per slice (N_S / #slices), else 0; row-major like the field.
std::vector<std::uint8_t> binary_space_time(const SpaceTimeField& c);

}  // namespace drumseg::fields
