// Axial segregation measures of a slice field (paper, eq. for Delta_seg).
// A field is piecewise constant on n equal slices covering [0, l]; only ratios enter, so
// counts per slice and concentrations per unit length give the same numbers.
#pragma once

#include <span>

namespace drumseg::fields {

// (1/(b-a)) * integral_a^b |c(z) - cbar| / cbar dz with cbar the mean of c over [a, b];
// a and b are fractions of the length (0 <= a < b <= 1), slices cut by a or b count in part.
// Zero for a uniform field, 1 for pure bands of equal total length; 0 when cbar == 0.
double segregation_over(std::span<const double> c, double a, double b);

struct Segregation {
  double total = 0;  // Delta_seg over [0, l]
  double left = 0;   // over [0, l/2], normalised by that half's own mean
  double right = 0;  // over [l/2, l]
};
Segregation segregation(std::span<const double> c);

}  // namespace drumseg::fields
