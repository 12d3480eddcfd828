// 1-D spectrum of a series sampled every `step` rotations: straight line removed, Hann taper,
// FFTW r2c. Bin m stands for frequency m / (n step) per rotation.
#pragma once

#include <complex>
#include <span>
#include <vector>

namespace drumseg::fields {

struct Spectrum1D {
  std::vector<double> frequency;                 // per rotation, bins 0..n/2
  std::vector<std::complex<double>> coefficient;
  std::vector<double> power;                     // |coefficient|^2
  double window_sum = 0;                         // sum of the taper, for amplitudes
  double window_power = 0;                       // sum of the taper's squares, for band_rms
  std::size_t samples = 0;
  // The amplitude of a sinusoid sitting on bin m: 2 |X_m| / sum(w).
  double amplitude(std::size_t m) const { return 2 * std::abs(coefficient[m]) / window_sum; }
};

Spectrum1D spectrum_1d(std::span<const double> x, double step);

// The rms of the detrended series' fluctuation at frequencies in [f0, f1] (per rotation), by
// Parseval over the tapered series: sqrt(2 sum |X_m|^2 / (n sum w^2)) over the bins in the band,
// bins 0 and n/2 excluded. For a stationary series the taper's sum w^2 undoes its attenuation.
double band_rms(const Spectrum1D& s, double f0, double f1);

// Bin of largest power at or above min_bin (min_bin if the spectrum is shorter).
std::size_t dominant_bin(const Spectrum1D& s, std::size_t min_bin);

// Phase of a relative to b at bin m: arg(A_m conj(B_m)) in (-pi, pi].
double cross_phase(const Spectrum1D& a, const Spectrum1D& b, std::size_t m);

}  // namespace drumseg::fields
