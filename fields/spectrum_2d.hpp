// The 2-D power spectrum of a space-time field (DESIGN.md, spectra): each slice's time series loses
// its straight line (the stationary bands), the field is Hann-tapered in t and in z, and FFTW's
// r2c transform runs over [n_t x n_z] with time as rows and z as columns. Rows keep the signed
// frequency (FFT order: 0, 1, ..., then negative), so the sign of omega against k tells a wave's
// direction; columns are k >= 0. Power is |G|^2 / (n_t n_z), doubled on the columns that stand for
// +k and -k, so that the power sums to the tapered field's sum of squares (Parseval).
//
// The dominant line is the frequency row whose power, summed over all wavenumbers, stands highest
// above the local background: the median of the row sums 2..half_width rows away (a line's Hann
// leakage fills its nearest rows, so they are left out; so are the rows nearer omega = 0 than
// min_frequency_bin, which detrending empties). Summing over k collects a standing
// oscillation, whose localised bands spread its power over many k, and averages the noise of
// 2 n_k bins. The line's wavenumber is the column of largest power in that row. Only rows at
// least min_frequency_bin from omega = 0 are searched: an oscillation must repeat at least that
// many times in the window, and slower change (a merging, coarsening drift) is not a line.
#pragma once

#include "fields/space_time.hpp"

#include <fftw3.h>

#include <complex>
#include <vector>

namespace drumseg::fields {

struct Spectrum2D {
  std::size_t n_t = 0, n_z = 0, n_k = 0;  // n_k = n_z / 2 + 1
  std::vector<double> power;              // [n_t x n_k]
  std::vector<double> frequency;          // per rotation, FFT order, n_t
  std::vector<double> wavenumber;         // cycles per m, n_k
  double at(std::size_t row, std::size_t column) const { return power[row * n_k + column]; }
};

struct LineOptions {
  std::size_t min_frequency_bin = 3;
  std::size_t half_width = 8;  // a median of 14 row sums
};

struct Line {
  std::size_t row = 0, column = 0;
  double frequency = 0;   // per rotation, signed
  double wavenumber = 0;  // cycles per m
  double power = 0;       // of the row, summed over k
  double ratio = 0;       // row power / its local median background
};

// The r2c transform of [rows x columns] real values, with buffers and plans made once.
class RealFft2D {
public:
  RealFft2D(std::size_t rows, std::size_t columns);
  ~RealFft2D();
  RealFft2D(const RealFft2D&) = delete;
  RealFft2D& operator=(const RealFft2D&) = delete;
  double* real() { return real_; }
  std::complex<double>* spectrum() { return reinterpret_cast<std::complex<double>*>(complex_); }
  void forward() { fftw_execute(forward_); }    // real -> spectrum
  void backward() { fftw_execute(backward_); }  // spectrum -> real (unnormalised; spectrum is destroyed)

private:
  double* real_;
  fftw_complex* complex_;
  fftw_plan forward_, backward_;
};

// Detrended in time per slice and Hann-tapered in t and z: what the 2-D transform sees.
std::vector<double> tapered(const std::vector<double>& values, std::size_t n_t, std::size_t n_z);

// Power of already tapered values, through fft (whose real() is overwritten).
std::vector<double> power_of(RealFft2D& fft, const std::vector<double>& tapered_values, std::size_t n_t,
                             std::size_t n_z);

Spectrum2D power_spectrum_2d(const SpaceTimeField& c);

// Per bin, the mean power of the same column over rows i - half_width .. i + half_width
// (circular); same layout as power.
std::vector<double> smoothed_power(const std::vector<double>& power, std::size_t n_t, std::size_t n_k,
                                   std::size_t half_width);
// Per bin, a continuum estimate that a line does not raise: the median of the same column over
// rows i - half_width .. i + half_width (circular), divided by the expected median of that many
// exponential variables (a periodogram bin's law), so that it estimates the mean. A line and its
// leakage fill 3 rows, fewer than half of 2 half_width + 1 >= 7; a monotone (red) continuum keeps
// its slope, the median of a monotone run being its middle value.
std::vector<double> median_smoothed_power(const std::vector<double>& power, std::size_t n_t, std::size_t n_k,
                                          std::size_t half_width);
// The searched row with the largest row power / background; ratio 0 if none can be searched.
Line strongest_line(const std::vector<double>& power, std::size_t n_t, std::size_t n_k, const LineOptions& options);
Line strongest_line(const Spectrum2D& s, const LineOptions& options);

}  // namespace drumseg::fields
