#include "fields/noise_floor.hpp"

#include "fields/slice_noise.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <stdexcept>

namespace drumseg::fields {

MixtureNoise mixture_noise(const SpaceTimeField& n_small, const SpaceTimeField& n_large, double v_small,
                           double v_large) {
  n_small.check("mixture_noise");
  if (n_large.values.size() != n_small.values.size())
    throw std::invalid_argument("mixture_noise: small and large counts differ in size");
  MixtureNoise out{n_small, n_small};
  const std::size_t nt = n_small.n_t(), nz = n_small.n_z();
  for (std::size_t t = 0; t < nt; ++t) {
    double ns = 0, nl = 0;
    for (std::size_t j = 0; j < nz; ++j) ns += n_small.at(t, j), nl += n_large.at(t, j);
    const double p = ns + nl > 0 ? ns / (ns + nl) : 0;
    const double vbar = p * v_small + (1 - p) * v_large;
    for (std::size_t j = 0; j < nz; ++j) {
      const std::size_t k = t * nz + j;
      const double volume = n_small.values[k] * v_small + n_large.values[k] * v_large;
      const double grains = volume / vbar;
      out.mean.values[k] = p * grains;
      const double var = grains > 0 ? random_mixture_variance(p, grains, v_small, v_large) : 0.0;
      out.sd.values[k] = volume / v_small * std::sqrt(var);
    }
  }
  return out;
}

namespace {

// E|X - c| for X normal with mean mu and standard deviation s.
double folded(double mu, double s, double c) {
  const double d = mu - c;
  if (!(s > 0)) return std::abs(d);
  const double u = d / s;
  return s * std::sqrt(2 / std::numbers::pi) * std::exp(-0.5 * u * u) + d * std::erf(u / std::numbers::sqrt2);
}

// As segregation_over (fields/metrics.cpp): the expectation over [a, b] (fractions of the length).
double floor_over(std::span<const double> mean, std::span<const double> sd, double a, double b) {
  const auto n = static_cast<double>(mean.size());
  double weight = 0, sum = 0;
  for (std::size_t j = 0; j < mean.size(); ++j) {
    const double lo = std::max(a, j / n), hi = std::min(b, (j + 1) / n);
    if (hi > lo) weight += hi - lo, sum += (hi - lo) * mean[j];
  }
  if (!(weight > 0) || !(sum > 0)) return 0;
  const double cbar = sum / weight;
  double acc = 0;
  for (std::size_t j = 0; j < mean.size(); ++j) {
    const double lo = std::max(a, j / n), hi = std::min(b, (j + 1) / n);
    if (hi > lo) acc += (hi - lo) * folded(mean[j], sd[j], cbar);
  }
  return acc / weight / cbar;
}

}  // namespace

SegregationFloor segregation_floor(const MixtureNoise& noise) {
  SegregationFloor f;
  for (std::size_t t = 0; t < noise.mean.n_t(); ++t) {
    const auto m = noise.mean.row(t), s = noise.sd.row(t);
    f.total.push_back(floor_over(m, s, 0, 1));
    f.left.push_back(floor_over(m, s, 0, 0.5));
    f.right.push_back(floor_over(m, s, 0.5, 1));
  }
  return f;
}

}  // namespace drumseg::fields
