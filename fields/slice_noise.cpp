#include "fields/slice_noise.hpp"

#include <cmath>
#include <cstddef>

namespace drumseg::fields {

double random_mixture_variance(double p, double grains, double v_small, double v_large) {
  if (!(grains > 0)) return std::nan("");
  const double mean_volume = p * v_small + (1 - p) * v_large;
  const double c = p * v_small / mean_volume;
  return c * (1 - c) * v_small * v_large / (grains * mean_volume * mean_volume);
}

double volume_fraction_variance(double c, double solid_volume, double v_small, double v_large) {
  if (!(solid_volume > 0)) return std::nan("");
  return c * (1 - c) * v_small * v_large * (c / v_small + (1 - c) / v_large) / solid_volume;
}

double slice_variance(double n_small, double n_large, double v_small, double v_large) {
  const double n = n_small + n_large;
  if (!(n > 0)) return std::nan("");
  return random_mixture_variance((n_small + 0.5) / (n + 1), n, v_small, v_large);
}

double frame_autocorrelation(const std::vector<double>& values, int cells) {
  if (cells <= 0) return 0;
  const std::size_t frames = values.size() / static_cast<std::size_t>(cells);
  double products = 0, squares = 0;
  for (int i = 0; i < cells; ++i) {
    double sum = 0;
    long n = 0;
    for (std::size_t f = 0; f < frames; ++f) {
      const double v = values[f * cells + i];
      if (!std::isnan(v)) sum += v, ++n;
    }
    if (n < 2) continue;
    const double mean = sum / n;
    for (std::size_t f = 0; f < frames; ++f) {
      const double d = values[f * cells + i] - mean;
      if (std::isnan(d)) continue;
      squares += d * d;
      if (f + 1 < frames && !std::isnan(values[(f + 1) * cells + i])) products += d * (values[(f + 1) * cells + i] - mean);
    }
  }
  return squares > 0 ? products / squares : 0;
}

double effective_sample_fraction(double rho) { return rho > 0 ? (1 - rho) / (1 + rho) : 1; }

}  // namespace drumseg::fields
