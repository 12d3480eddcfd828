// The coarsening law of a band-count series N(t) (docs/analysis.md, "Coarsening laws"): three
// two-parameter laws, each written as N(t) and fitted by least squares in N:
//   inverse_log  N = a / ln(t / t0)     (band length ~ ln t, as in 1-D Cahn-Hilliard coarsening,
//                                         whose kinks interact through exponential tails; b = ln t0)
//   logarithmic  N = a - b ln t
//   power        N = a t^-b
// compared by AICc (Gaussian residuals of one unknown variance: k = 3 with it), with 95 % profile-
// likelihood intervals of a and b. Successive frames of a band count are not independent (N holds
// its value between mergings), so AICc and the intervals count n_eff = n (1 - rho) / (1 + rho)
// samples, rho the lag-1 autocorrelation of the closest law's residuals. When the runner-up's AICc
// is within `threshold` of the best, or n_eff <= 4 leaves AICc undefined, the data cannot tell the
// laws apart: `decided` is false, an allowed outcome (a run has few mergings).
// Times are in rotations and must be positive.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace drumseg::coupling {

enum class LawKind { logarithmic, power, inverse_log };
const char* law_name(LawKind k);
// The kind a law's name stands for; throws std::invalid_argument for an unknown name.
LawKind law_kind(const std::string& name);

// AICc needs n > k + 1 = 4 samples (and n_eff > 4 to be defined).
constexpr std::size_t min_law_samples = 5;

struct Interval {
  double low = -std::numeric_limits<double>::infinity();
  double high = std::numeric_limits<double>::infinity();
  bool contains(double v) const { return low <= v && v <= high; }
};

struct LawFit {
  LawKind kind = LawKind::logarithmic;
  double a = 0, b = 0;
  // 95 % profile-likelihood intervals; an end is infinite where the profile stays below the
  // threshold out to the searched range (the data do not bound the parameter on that side).
  Interval a_interval, b_interval;
  // The least-squares minimum lies inside the searched range (inverse_log: t0 not driven to 0,
  // where the law becomes the logarithmic one; power: b within +-50 / range of ln t).
  bool converged = true;
  double rss = 0;        // sum of squared residuals in N
  double effective_samples = 0;  // n_eff, as above
  double aicc = 0;  // n_eff ln(rss / n) + 2k + 2k(k + 1) / (n_eff - k - 1), k = 3; NaN if n_eff <= 4
  double rms = 0;        // root-mean-square residual in N over the samples
  double r_squared = 0;  // 1 - SS_res / SS_tot in N; 1 when N is constant and the fit exact
  std::size_t samples = 0;
  double evaluate(double t) const;
  std::string formula() const;  // e.g. "N = 12.3 - 1.05 ln t"
};

struct LawComparison {
  std::vector<LawFit> fits;  // every law fitted, lowest AICc (= lowest RSS: equal k, one n_eff) first
  double effective_samples = 0;  // n_eff of the first law's residuals, used for every law
  double threshold = 0;          // AICc difference below which two laws are indistinguishable
  bool decided = false;          // AICc defined and the runner-up at least `threshold` above the best
  const LawFit& best() const { return fits.front(); }
  double delta(std::size_t i) const { return fits[i].aicc - fits.front().aicc; }
};

// Burnham and Anderson's scale: a law within 4 of the best keeps "considerable" support (its
// Akaike weight is at least exp(-2) = 0.14 of the best's).
constexpr double default_aicc_threshold = 4;

// Each law fitted to (t, N) for t >= from; throws std::invalid_argument with fewer than
// min_law_samples samples or a time that is not positive.
LawFit fit_law(LawKind kind, const std::vector<double>& t, const std::vector<double>& n, double from = 0);
LawComparison compare_coarsening_laws(const std::vector<double>& t, const std::vector<double>& n, double from = 0,
                                      double threshold = default_aicc_threshold);
// The law of lowest AICc (compare_coarsening_laws(...).best()).
LawFit fit_coarsening_law(const std::vector<double>& t, const std::vector<double>& n, double from = 0);

}  // namespace drumseg::coupling
