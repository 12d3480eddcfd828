#include "fields/spectrum_1d.hpp"

#include "fields/windowing.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace drumseg::fields {

Spectrum1D spectrum_1d(std::span<const double> x, double step) {
  if (x.size() < 4) throw std::invalid_argument("spectrum_1d: need at least 4 samples");
  const std::size_t n = x.size(), half = n / 2 + 1;
  std::vector<double> in(x.begin(), x.end());
  remove_linear_trend(in);
  const auto w = hann(n);
  Spectrum1D s;
  for (std::size_t i = 0; i < n; ++i) {
    in[i] *= w[i];
    s.window_sum += w[i];
    s.window_power += w[i] * w[i];
  }
  s.samples = n;
  s.coefficient.resize(half);
  // FFTW_ESTIMATE leaves the arrays untouched while planning; std::complex is layout-compatible.
  fftw_plan plan = fftw_plan_dft_r2c_1d(static_cast<int>(n), in.data(),
                                        reinterpret_cast<fftw_complex*>(s.coefficient.data()), FFTW_ESTIMATE);
  if (!plan) throw std::runtime_error("FFTW could not plan a 1-D transform");
  fftw_execute(plan);
  fftw_destroy_plan(plan);
  for (std::size_t m = 0; m < half; ++m) {
    s.frequency.push_back(static_cast<double>(m) / (static_cast<double>(n) * step));
    s.power.push_back(std::norm(s.coefficient[m]));
  }
  return s;
}

double band_rms(const Spectrum1D& s, double f0, double f1) {
  double sum = 0;
  for (std::size_t m = 1; m < s.power.size(); ++m)
    if (2 * m != s.samples && s.frequency[m] >= f0 && s.frequency[m] <= f1) sum += s.power[m];
  return std::sqrt(2 * sum / (static_cast<double>(s.samples) * s.window_power));
}

std::size_t dominant_bin(const Spectrum1D& s, std::size_t min_bin) {
  if (min_bin >= s.power.size()) return std::min(min_bin, s.power.size() - 1);
  return static_cast<std::size_t>(std::max_element(s.power.begin() + static_cast<std::ptrdiff_t>(min_bin), s.power.end()) -
                                  s.power.begin());
}

double cross_phase(const Spectrum1D& a, const Spectrum1D& b, std::size_t m) {
  return std::arg(a.coefficient.at(m) * std::conj(b.coefficient.at(m)));
}

}  // namespace drumseg::fields
