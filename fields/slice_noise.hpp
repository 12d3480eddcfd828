// The noise of a slice's small-grain volume fraction c = N_S v_S / (N_S v_S + N_L v_L): what a
// random mixture of the slice's grains gives (the binomial floor), and how the correlation of
// successive frames (which share most of a slice's grains) reduces the independent samples.
// One model for the analysis and the fits (docs/coupling.md, Noise).
#pragma once

#include <vector>

namespace drumseg::fields {

// Variance of c for a slice of `grains` grains, each small independently with probability
// `small_number_fraction` (binomial N_S at fixed N), to first order in 1/N (delta method):
//   var c = c (1 - c) v_S v_L / (N vbar^2),  vbar = p v_S + (1 - p) v_L the mean grain volume.
// Equal volumes give the binomial p (1 - p) / N. Volumes in any common unit (r^3 will do).
double random_mixture_variance(double small_number_fraction, double grains, double v_small, double v_large);

// The same at volume fraction c for a slice of solid volume V = N vbar:
//   var c = c (1 - c) v_S v_L (c / v_S + (1 - c) / v_L) / V.
// Weights from a model's c at the slice's volume are free of the observation's own noise, which
// weights from the observed counts are not (they favour the noise that lowers the variance).
double volume_fraction_variance(double c, double solid_volume, double v_small, double v_large);

// The same at a slice's observed counts, with p = (N_S + 1/2) / (N + 1) (Jeffreys' estimate) so that
// a pure slice keeps a finite variance; NaN for an empty slice.
double slice_variance(double n_small, double n_large, double v_small, double v_large);

// Lag-1 autocorrelation over frames of a [frames x cells] field (NaN entries skipped), each cell's
// mean removed, pooled over cells: sum of products of successive deviations over the sum of squares.
double frame_autocorrelation(const std::vector<double>& values, int cells);

// n_eff / n for noise correlated from frame to frame like AR(1) with lag-1 correlation rho:
// (1 - rho) / (1 + rho), the variance ratio of a long mean; 1 for rho <= 0 (no credit for
// anticorrelation, which an estimate from few frames can show by chance).
double effective_sample_fraction(double rho);

}  // namespace drumseg::fields
