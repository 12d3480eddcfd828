#include "fields/line_significance.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

namespace drumseg::fields {

namespace {

// A real field's spectrum is Hermitian: on the k = 0 column (and an even n_z's Nyquist column)
// the coefficient at -omega is the conjugate of that at +omega, and the self-conjugate rows are real.
void make_hermitian_column(std::complex<double>* x, std::size_t n_t, std::size_t n_k, std::size_t j) {
  for (std::size_t i = 1; 2 * i < n_t; ++i) x[(n_t - i) * n_k + j] = std::conj(x[i * n_k + j]);
  x[j] = x[j].real();
  if (n_t % 2 == 0) x[(n_t / 2) * n_k + j] = x[(n_t / 2) * n_k + j].real();
}

}  // namespace

Significance line_significance(const Spectrum2D& data, const Line& line, const SignificanceOptions& options,
                               const std::function<void(int, int)>& progress) {
  if (options.surrogates < 1) throw std::invalid_argument("line_significance: need at least one surrogate");
  const std::size_t n_t = data.n_t, n_z = data.n_z, n_k = data.n_k;
  // The null's continuum is a running median over 2 half_width + 1 rows: a running mean would lend
  // every surrogate a share of a strong line's power, and the test's power could never reach 1.
  const auto background = median_smoothed_power(data.power, n_t, n_k, options.smoothing_half_width);
  RealFft2D fft(n_t, n_z);
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> gauss;
  Significance s;
  s.surrogates = options.surrogates;
  std::vector<double> field(n_t * n_z);
  for (int k = 0; k < options.surrogates; ++k) {
    std::complex<double>* x = fft.spectrum();
    for (std::size_t i = 0; i < n_t * n_k; ++i) {
      const double sd = std::sqrt(0.5 * background[i]);
      x[i] = {sd * gauss(rng), sd * gauss(rng)};
    }
    make_hermitian_column(x, n_t, n_k, 0);
    if (n_z % 2 == 0) make_hermitian_column(x, n_t, n_k, n_k - 1);
    fft.backward();
    std::copy(fft.real(), fft.real() + n_t * n_z, field.begin());
    const Line strongest = strongest_line(power_of(fft, tapered(field, n_t, n_z), n_t, n_z), n_t, n_k, options.line);
    if (strongest.ratio >= line.ratio) ++s.exceeded;
    s.drawn = k + 1;
    if (progress) progress(k + 1, options.surrogates);
    if (options.stop_after > 0 && s.exceeded >= options.stop_after) break;
  }
  s.p_value = (1.0 + s.exceeded) / (1.0 + s.surrogates);
  return s;
}

}  // namespace drumseg::fields
