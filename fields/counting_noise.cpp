#include "fields/counting_noise.hpp"

#include "fields/slice_noise.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace drumseg::fields {

std::vector<double> slice_volumes(const h5::File& run, double volume_ratio) {
  const auto n_small = run.read<double>("/fields/n_small"), n_large = run.read<double>("/fields/n_large");
  const std::size_t slices = run.dims("/fields/n_small").at(1), frames = n_small.size() / slices;
  if (frames == 0 || n_large.size() != n_small.size())
    throw std::invalid_argument("slice volumes: /fields/n_small and /fields/n_large must be non-empty and alike");
  std::vector<double> volume(slices, 0.0);
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t j = 0; j < slices; ++j)
      volume[j] += (n_small[f * slices + j] + volume_ratio * n_large[f * slices + j]) / static_cast<double>(frames);
  return volume;
}

SpaceTimeField with_counting_noise(const SpaceTimeField& c, const CountingNoise& noise) {
  c.check("counting noise");
  if (noise.volumes.empty() || (c.n_t() < 2 && noise.rho > 0) || !(noise.rho >= 0 && noise.rho < 1) || !(noise.rho_step > 0))
    throw std::invalid_argument("counting noise: need slice volumes, 0 <= rho < 1 and, with rho > 0, two frames");
  double mean_volume = 0;
  for (double v : noise.volumes) mean_volume += v / static_cast<double>(noise.volumes.size());
  const std::size_t nz = c.n_z();
  const double rho = noise.rho > 0 ? std::pow(noise.rho, (c.rotations[1] - c.rotations[0]) / noise.rho_step) : 0.0;
  const double innovation = std::sqrt(1 - rho * rho);
  std::mt19937_64 rng(noise.seed);
  std::normal_distribution<double> normal(0, 1);
  // Each slice's noise starts from its stationary distribution, so no frame is special.
  std::vector<double> e(nz);
  for (double& v : e) v = normal(rng);
  SpaceTimeField noisy = c;
  for (std::size_t f = 0; f < c.n_t(); ++f)
    for (std::size_t j = 0; j < nz; ++j) {
      if (f > 0) e[j] = rho * e[j] + innovation * normal(rng);
      const double x = std::clamp(c.at(f, j), 0.0, 1.0);
      const double volume = nz == noise.volumes.size() ? noise.volumes[j] : mean_volume;
      noisy.values[f * nz + j] += noise.scale * e[j] * std::sqrt(volume_fraction_variance(x, volume, 1, noise.volume_ratio));
    }
  return noisy;
}

}  // namespace drumseg::fields
