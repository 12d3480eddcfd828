#include "fields/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>

namespace drumseg::fields {

double segregation_over(std::span<const double> c, double a, double b) {
  if (c.empty()) throw std::invalid_argument("segregation_over: empty field");
  if (!(0 <= a && a < b && b <= 1))
    throw std::invalid_argument("segregation_over: need 0 <= a < b <= 1");
  const auto n = static_cast<double>(c.size());
  // Work in slice units so that slice i is exactly [i, i+1] and full weights are exactly 1.
  const double lo = a * n;
  const double hi = b * n;
  const auto first = static_cast<std::size_t>(std::floor(lo));
  const auto last = std::min(c.size(), static_cast<std::size_t>(std::ceil(hi)));
  const auto weight = [&](std::size_t i) {
    const auto left = static_cast<double>(i);
    return std::max(0.0, std::min(hi, left + 1) - std::max(lo, left));
  };

  // Summing offsets from one slice's value makes a uniform field's mean exact, hence its
  // segregation exactly zero, and loses less precision on nearly uniform fields.
  const double reference = c[first];
  double offset = 0;
  for (std::size_t i = first; i < last; ++i) offset += weight(i) * (c[i] - reference);
  const double mean = reference + offset / (hi - lo);
  if (mean == 0) return 0;

  double deviation = 0;
  for (std::size_t i = first; i < last; ++i) deviation += weight(i) * std::abs(c[i] - mean);
  return deviation / (hi - lo) / mean;
}

Segregation segregation(std::span<const double> c) {
  return {segregation_over(c, 0, 1), segregation_over(c, 0, 0.5), segregation_over(c, 0.5, 1)};
}

}  // namespace drumseg::fields
