// The coarsening law of a band-count series N(t): the two-parameter laws 1-D coarsening is
// known for, each fitted by linear least squares, and the better of the two by its root-mean-
// square residual in N (both have two parameters, so the residual alone compares them):
//   logarithmic  N = a - b ln t          (Cahn-Hilliard-like 1-D coarsening: kinks interact
//                                         through exponential tails, the band length grows ~ ln t)
//   power        N = a t^-b              (fitted as ln N = ln a - b ln t; needs N > 0)
// Times are in rotations and must be positive. Samples weigh equally, so a series sampled
// geometrically in t weighs each decade alike.
#pragma once

#include <string>
#include <vector>

namespace drumseg::coupling {

enum class LawKind { logarithmic, power };
const char* law_name(LawKind k);

struct LawFit {
  LawKind kind = LawKind::logarithmic;
  double a = 0, b = 0;
  double rms = 0;        // root-mean-square residual in N over the samples
  double r_squared = 0;  // 1 - SS_res / SS_tot in N; 1 when N is constant and the fit exact
  std::size_t samples = 0;
  double evaluate(double t) const;
  std::string formula() const;  // e.g. "N = 12.3 - 1.05 ln t"
};

// Both laws fitted to (t, N) for t >= from; throws std::invalid_argument with fewer than 3 samples.
LawFit fit_logarithmic(const std::vector<double>& t, const std::vector<double>& n, double from = 0);
LawFit fit_power(const std::vector<double>& t, const std::vector<double>& n, double from = 0);
// The better of the two (the power law only where every N > 0).
LawFit fit_coarsening_law(const std::vector<double>& t, const std::vector<double>& n, double from = 0);

}  // namespace drumseg::coupling
