// What every spectrum does to a series first: remove its least-squares straight line (the
// stationary band pattern and slow drift would otherwise dominate omega = 0 and leak), then taper
// it with a Hann window (sidelobes at -31 dB instead of -13 dB for the bare rectangle).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace drumseg::fields {

// w_n = sin^2(pi (n + 1/2) / N), n = 0..N-1: symmetric, never exactly zero.
std::vector<double> hann(std::size_t n);

// Subtracts the least-squares line through (n, x_n) in place.
void remove_linear_trend(std::span<double> x);

// Equal spacing of frame times (rotations) or a std::invalid_argument; returns the spacing.
double uniform_step(std::span<const double> t, const char* what);

}  // namespace drumseg::fields
