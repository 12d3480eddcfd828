#include "fields/oscillation_power.hpp"

#include "fields/slice_noise.hpp"
#include "fields/spectrum_2d.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace drumseg::fields {

SpaceTimeField oscillating_field(const PowerScenario& s, double amplitude, std::uint64_t seed) {
  if (s.slices < 4 || !(s.step > 0) || !(s.window >= 16 * s.step) || !(s.rho >= 0 && s.rho < 1))
    throw std::invalid_argument("oscillation power: need 4 slices, 16 frames and 0 <= rho < 1");
  constexpr double pi = std::numbers::pi;
  const double v_small = 1, v_large = std::pow(s.radius_ratio, 3);
  const double volume = (s.n_small * v_small + s.n_large * v_large) / static_cast<double>(s.slices);
  SpaceTimeField f;
  f.length = s.length;
  std::vector<double> sigma;
  for (std::size_t j = 0; j < s.slices; ++j) {
    const double z = s.length * (static_cast<double>(j) + 0.5) / static_cast<double>(s.slices);
    f.z.push_back(z);
    const double c = 0.5 + 0.3 * std::cos(4 * pi * z / s.length);
    sigma.push_back(std::sqrt(slice_variance(c * volume / v_small, (1 - c) * volume / v_large, v_small, v_large)));
  }
  const auto frames = static_cast<std::size_t>(std::llround(s.window / s.step)) + 1;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0, 1);
  // Each slice's noise starts from its stationary distribution, so no frame is special.
  std::vector<double> e(s.slices);
  for (double& v : e) v = normal(rng);
  const double innovation = std::sqrt(1 - s.rho * s.rho);
  for (std::size_t i = 0; i < frames; ++i) {
    const double t = static_cast<double>(i) * s.step;
    f.rotations.push_back(t);
    const double shift = amplitude * std::sin(2 * pi * t / s.period);
    for (std::size_t j = 0; j < s.slices; ++j) {
      if (i > 0) e[j] = s.rho * e[j] + innovation * normal(rng);
      // The left half's bands move by +shift, the right half's by -shift; c0 is even about l/2,
      // so the field stays continuous there.
      const double moved = f.z[j] - (f.z[j] < s.length / 2 ? shift : -shift);
      f.values.push_back(0.5 + 0.3 * std::cos(4 * pi * moved / s.length) + sigma[j] * e[j]);
    }
  }
  return f;
}

Detection detection_probability(const PowerScenario& s, double amplitude, int trials, double alpha,
                                const SignificanceOptions& options, std::uint64_t seed) {
  Detection d;
  // p <= alpha needs at most floor(alpha (1 + surrogates)) - 1 exceedances: one more decides "no".
  SignificanceOptions o = options;
  o.stop_after = std::max(1, static_cast<int>(std::floor(alpha * (1 + options.surrogates) + 1e-9)));
  for (int k = 0; k < trials; ++k) {
    const Spectrum2D spectrum = power_spectrum_2d(oscillating_field(s, amplitude, seed + 2 * k));
    o.seed = seed + 2 * k + 1;
    const Line line = strongest_line(spectrum, o.line);
    d.detected += line_significance(spectrum, line, o).p_value <= alpha;
    ++d.trials;
  }
  return d;
}

}  // namespace drumseg::fields
