#include "fields/spectrum_2d.hpp"

#include "fields/windowing.hpp"

#include <algorithm>
#include <new>
#include <stdexcept>

namespace drumseg::fields {

RealFft2D::RealFft2D(std::size_t rows, std::size_t columns) {
  const std::size_t half = columns / 2 + 1;
  real_ = fftw_alloc_real(rows * columns);
  complex_ = fftw_alloc_complex(rows * half);
  if (!real_ || !complex_) throw std::bad_alloc();
  const int r = static_cast<int>(rows), c = static_cast<int>(columns);
  forward_ = fftw_plan_dft_r2c_2d(r, c, real_, complex_, FFTW_ESTIMATE);
  backward_ = fftw_plan_dft_c2r_2d(r, c, complex_, real_, FFTW_ESTIMATE);
  if (!forward_ || !backward_) throw std::runtime_error("FFTW could not plan a 2-D transform");
}

RealFft2D::~RealFft2D() {
  fftw_destroy_plan(forward_);
  fftw_destroy_plan(backward_);
  fftw_free(real_);
  fftw_free(complex_);
}

std::vector<double> tapered(const std::vector<double>& values, std::size_t n_t, std::size_t n_z) {
  std::vector<double> out(values.size());
  std::vector<double> column(n_t);
  const auto wt = hann(n_t), wz = hann(n_z);
  for (std::size_t j = 0; j < n_z; ++j) {
    for (std::size_t i = 0; i < n_t; ++i) column[i] = values[i * n_z + j];
    remove_linear_trend(column);
    for (std::size_t i = 0; i < n_t; ++i) out[i * n_z + j] = column[i] * wt[i] * wz[j];
  }
  return out;
}

std::vector<double> power_of(RealFft2D& fft, const std::vector<double>& tapered_values, std::size_t n_t,
                             std::size_t n_z) {
  std::copy(tapered_values.begin(), tapered_values.end(), fft.real());
  fft.forward();
  const std::size_t n_k = n_z / 2 + 1;
  const double norm = 1.0 / static_cast<double>(n_t * n_z);
  std::vector<double> p(n_t * n_k);
  for (std::size_t j = 0; j < n_k; ++j) {
    // Columns 1..ceil(n_z/2)-1 stand for both +k and -k; k = 0 and an even n_z's Nyquist once.
    const bool paired = j > 0 && 2 * j != n_z;
    for (std::size_t i = 0; i < n_t; ++i) p[i * n_k + j] = (paired ? 2 : 1) * norm * std::norm(fft.spectrum()[i * n_k + j]);
  }
  return p;
}

Spectrum2D power_spectrum_2d(const SpaceTimeField& c) {
  c.check("power_spectrum_2d");
  const double step = uniform_step(c.rotations, "power_spectrum_2d");
  Spectrum2D s;
  s.n_t = c.n_t();
  s.n_z = c.n_z();
  s.n_k = s.n_z / 2 + 1;
  RealFft2D fft(s.n_t, s.n_z);
  s.power = power_of(fft, tapered(c.values, s.n_t, s.n_z), s.n_t, s.n_z);
  for (std::size_t i = 0; i < s.n_t; ++i) {
    const double m = 2 * i <= s.n_t ? static_cast<double>(i) : static_cast<double>(i) - static_cast<double>(s.n_t);
    s.frequency.push_back(m / (static_cast<double>(s.n_t) * step));
  }
  const double dz = c.length / static_cast<double>(s.n_z);
  for (std::size_t j = 0; j < s.n_k; ++j) s.wavenumber.push_back(static_cast<double>(j) / (static_cast<double>(s.n_z) * dz));
  return s;
}

namespace {

// Median of values[(i +- d) mod n] for d = 2..half_width, skipping rows nearer omega = 0 than
// min_bin (detrending empties them, which would pull the median down): a line's Hann leakage
// fills its nearest rows, so they are left out. Frequency is circular in FFT order (rows past
// Nyquist are the negative frequencies). The row itself if no neighbour qualifies.
double median_around(const std::vector<double>& values, std::size_t stride, std::size_t offset, std::size_t n,
                     std::size_t i, const LineOptions& options, std::vector<double>& window) {
  window.clear();
  const auto add = [&](std::size_t row) {
    if (std::min(row, n - row) >= options.min_frequency_bin) window.push_back(values[row * stride + offset]);
  };
  for (std::size_t d = 2; d <= options.half_width && 2 * d < n; ++d) {
    add((i + d) % n);
    add((i + n - d) % n);
  }
  if (window.empty()) return values[i * stride + offset];
  const auto mid = window.begin() + static_cast<std::ptrdiff_t>(window.size() / 2);
  std::nth_element(window.begin(), mid, window.end());
  return *mid;
}

}  // namespace

std::vector<double> smoothed_power(const std::vector<double>& power, std::size_t n_t, std::size_t n_k,
                                   std::size_t half_width) {
  std::vector<double> out(power.size(), 0.0);
  const std::size_t span = std::min(2 * half_width + 1, n_t);
  for (std::size_t j = 0; j < n_k; ++j)
    for (std::size_t i = 0; i < n_t; ++i) {
      double sum = 0;
      for (std::size_t d = 0; d < span; ++d) sum += power[((i + n_t + d - span / 2) % n_t) * n_k + j];
      out[i * n_k + j] = sum / static_cast<double>(span);
    }
  return out;
}

std::vector<double> median_smoothed_power(const std::vector<double>& power, std::size_t n_t, std::size_t n_k,
                                          std::size_t half_width) {
  const std::size_t span = std::min(2 * half_width + 1, n_t);
  // E[median of span exponentials of mean 1] = sum_{i = (span + 1) / 2}^{span} 1 / i (span odd).
  double expected_median = 0;
  for (std::size_t i = (span + 1) / 2; i <= span; ++i) expected_median += 1.0 / static_cast<double>(i);
  std::vector<double> out(power.size(), 0.0), window(span);
  for (std::size_t j = 0; j < n_k; ++j)
    for (std::size_t i = 0; i < n_t; ++i) {
      for (std::size_t d = 0; d < span; ++d) window[d] = power[((i + n_t + d - span / 2) % n_t) * n_k + j];
      std::nth_element(window.begin(), window.begin() + span / 2, window.end());
      out[i * n_k + j] = window[span / 2] / expected_median;
    }
  return out;
}

Line strongest_line(const std::vector<double>& power, std::size_t n_t, std::size_t n_k, const LineOptions& options) {
  std::vector<double> rows(n_t, 0.0), window;
  for (std::size_t i = 0; i < n_t; ++i)
    for (std::size_t j = 0; j < n_k; ++j) rows[i] += power[i * n_k + j];
  Line best;
  for (std::size_t i = 0; i < n_t; ++i) {
    if (std::min(i, n_t - i) < options.min_frequency_bin) continue;  // rows from omega = 0
    const double b = median_around(rows, 1, 0, n_t, i, options, window);
    const double ratio = b > 0 ? rows[i] / b : 0;
    if (ratio > best.ratio) best = {i, 0, 0, 0, rows[i], ratio};
  }
  for (std::size_t j = 1; j < n_k; ++j)
    if (power[best.row * n_k + j] > power[best.row * n_k + best.column]) best.column = j;
  return best;
}

Line strongest_line(const Spectrum2D& s, const LineOptions& options) {
  Line l = strongest_line(s.power, s.n_t, s.n_k, options);
  l.frequency = s.frequency[l.row];
  l.wavenumber = s.wavenumber[l.column];
  return l;
}

}  // namespace drumseg::fields
