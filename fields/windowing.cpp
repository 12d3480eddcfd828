#include "fields/windowing.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace drumseg::fields {

std::vector<double> hann(std::size_t n) {
  std::vector<double> w(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = std::sin(std::numbers::pi * (static_cast<double>(i) + 0.5) / static_cast<double>(n));
    w[i] = s * s;
  }
  return w;
}

void remove_linear_trend(std::span<double> x) {
  const auto n = static_cast<double>(x.size());
  if (x.size() < 2) {
    for (double& v : x) v = 0;
    return;
  }
  const double tm = 0.5 * (n - 1);
  double xm = 0;
  for (double v : x) xm += v;
  xm /= n;
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double dt = static_cast<double>(i) - tm;
    sxy += dt * (x[i] - xm);
    sxx += dt * dt;
  }
  const double slope = sxy / sxx;
  for (std::size_t i = 0; i < x.size(); ++i) x[i] -= xm + slope * (static_cast<double>(i) - tm);
}

double uniform_step(std::span<const double> t, const char* what) {
  if (t.size() < 2) throw std::invalid_argument(std::string(what) + ": need at least two frames");
  const double step = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  if (!(step > 0)) throw std::invalid_argument(std::string(what) + ": frame times do not increase");
  // Frames sit on a grid of whole sample intervals (docs/ARCHITECTURE.md); allow round-off only.
  constexpr double tolerance = 1e-3;
  for (std::size_t i = 1; i < t.size(); ++i)
    if (std::abs(t[i] - t[i - 1] - step) > tolerance * step)
      throw std::invalid_argument(std::string(what) + ": frames are not equally spaced in time (near rotation " +
                                  std::to_string(t[i]) + ")");
  return step;
}

}  // namespace drumseg::fields
