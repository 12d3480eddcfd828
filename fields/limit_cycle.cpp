#include "fields/limit_cycle.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace drumseg::fields {

double saturation_start(const SpaceTimeField& c, double span, double share) {
  c.check("saturation");
  const std::size_t nt = c.n_t(), nz = c.n_z();
  std::vector<double> square(nt);
  for (std::size_t f = 0; f < nt; ++f) {
    double mean = 0, s = 0;
    for (std::size_t j = 0; j < nz; ++j) mean += c.at(f, j) / static_cast<double>(nz);
    for (std::size_t j = 0; j < nz; ++j) s += (c.at(f, j) - mean) * (c.at(f, j) - mean) / static_cast<double>(nz);
    square[f] = s;
  }
  std::vector<double> amplitude(nt);
  std::size_t first = 0;
  double sum = 0;
  for (std::size_t f = 0; f < nt; ++f) {
    sum += square[f];
    while (c.rotations[first] < c.rotations[f] - span) sum -= square[first++];
    amplitude[f] = std::sqrt(sum / static_cast<double>(f - first + 1));
  }
  std::size_t start = nt - 1;
  while (start > 0 && amplitude[start - 1] >= share * amplitude.back()) --start;
  return c.rotations[start];
}

double autocorrelation_period(const SpaceTimeField& c) {
  c.check("period");
  const std::size_t nt = c.n_t(), nz = c.n_z();
  if (nt < 8) return 0;
  std::vector<double> x(c.values);
  for (std::size_t j = 0; j < nz; ++j) {
    double mean = 0;
    for (std::size_t f = 0; f < nt; ++f) mean += x[f * nz + j] / static_cast<double>(nt);
    for (std::size_t f = 0; f < nt; ++f) x[f * nz + j] -= mean;
  }
  auto r = [&](std::size_t lag) {
    double s = 0;
    for (std::size_t f = 0; f + lag < nt; ++f)
      for (std::size_t j = 0; j < nz; ++j) s += x[f * nz + j] * x[(f + lag) * nz + j];
    return s / static_cast<double>(nt - lag);
  };
  std::size_t lag = 1;
  while (lag < nt / 2 && r(lag + 1) <= r(lag)) ++lag;
  while (lag < nt / 2 && r(lag + 1) > r(lag)) ++lag;
  if (lag >= nt / 2) return 0;
  const double a = r(lag - 1), b = r(lag), d = r(lag + 1);
  return (static_cast<double>(lag) + 0.5 * (a - d) / (a - 2 * b + d)) * (c.rotations[1] - c.rotations[0]);
}

double oscillation_amplitude(const SpaceTimeField& c, double period) {
  c.check("oscillation amplitude");
  const double step = c.rotations[1] - c.rotations[0];
  const double cycles = std::floor((c.rotations.back() - c.rotations.front() + step) / period);
  const auto frames = static_cast<std::size_t>(std::llround(cycles * period / step));
  if (!(period > 0) || cycles < 1 || frames < 2)
    throw std::invalid_argument("oscillation amplitude: the frames must cover one period");
  double sum = 0;
  for (std::size_t j = 0; j < c.n_z(); ++j) {
    double mean = 0, a = 0, b = 0;
    for (std::size_t f = 0; f < frames; ++f) mean += c.at(f, j) / static_cast<double>(frames);
    for (std::size_t f = 0; f < frames; ++f) {
      const double phase = 2 * std::numbers::pi * static_cast<double>(f) * step / period;
      a += 2 * (c.at(f, j) - mean) * std::cos(phase) / static_cast<double>(frames);
      b += 2 * (c.at(f, j) - mean) * std::sin(phase) / static_cast<double>(frames);
    }
    sum += (a * a + b * b) / static_cast<double>(c.n_z());
  }
  return std::sqrt(sum);
}

}  // namespace drumseg::fields
