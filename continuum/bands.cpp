#include "continuum/bands.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace drumseg::continuum {

int band_count(std::span<const double> c, double min_contrast, double dead_zone) {
  if (c.empty()) return 0;
  const double mean = std::accumulate(c.begin(), c.end(), 0.0) / static_cast<double>(c.size());
  double largest = 0;
  for (double v : c) largest = std::max(largest, std::abs(v - mean));
  if (largest == 0 || largest < min_contrast) return 0;
  int bands = 0, side = 0;
  for (double v : c) {
    const double d = v - mean;
    if (std::abs(d) < dead_zone * largest) continue;
    const int s = d > 0 ? 1 : -1;
    if (s != side) ++bands;
    side = s;
  }
  return bands;
}

}  // namespace drumseg::continuum
