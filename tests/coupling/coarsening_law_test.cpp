// The coarsening laws are recovered from band counts made by a known law, their parameters lie
// in their 95 % intervals as often as the level says, and few steps leave them indistinguishable.
#include "coupling/coarsening_law.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace drumseg::coupling {
namespace {

std::vector<double> geometric(double from, double to, int n) {
  std::vector<double> t;
  for (int k = 0; k < n; ++k) t.push_back(from * std::pow(to / from, k / (n - 1.0)));
  return t;
}

struct Truth {
  LawKind kind;
  double a, b;
};

// N(t) of each law over t = 5 .. 2000 rotations, N from about 25 down to 3-5: the laws differ
// by up to 1.5 bands in the middle of the record, where the same ends are matched.
const Truth truths[] = {{LawKind::inverse_log, 30, std::log(2.0)}, {LawKind::logarithmic, 30, 3.5},
                        {LawKind::power, 40, 0.35}};

std::vector<double> counts(const Truth& law, const std::vector<double>& t, double sigma, std::uint64_t seed) {
  LawFit f;
  f.kind = law.kind;
  f.a = law.a;
  f.b = law.b;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, sigma);
  std::vector<double> n;
  for (double v : t) n.push_back(f.evaluate(v) + (sigma > 0 ? noise(rng) : 0));
  return n;
}

// Exact counts: the true law has the least residual. (Whether it is "decided" is not asked: its
// residuals are round-off, in long correlated runs, so n_eff says nothing there.)
TEST(CoarseningLaw, RecoversEachExactLaw) {
  const auto t = geometric(5, 2000, 40);
  for (const Truth& truth : truths) {
    const LawComparison c = compare_coarsening_laws(t, counts(truth, t, 0, 0));
    EXPECT_EQ(c.best().kind, truth.kind) << law_name(truth.kind);
    EXPECT_TRUE(c.best().converged) << law_name(truth.kind);
    // The golden-section search ends at a relative width of 1e-13 in its parameter, and the
    // residual's flatness there leaves about sqrt(machine epsilon), 1e-8, in b and so in a.
    EXPECT_NEAR(c.best().a, truth.a, 1e-6 * truth.a) << law_name(truth.kind);
    EXPECT_NEAR(c.best().b, truth.b, 1e-6) << law_name(truth.kind);
    EXPECT_NEAR(c.best().r_squared, 1, 1e-10);
  }
}

// With Gaussian noise of 0.1 band, 20 seeds per law: the true law must win decidedly in at least
// 18 of 20 (the AICc differences of a noise-free record are hundreds at this noise level, so a
// loss is a defect, not bad luck), and each parameter's 95 % interval must hold the truth in at
// least 15 of 20: fewer has probability 0.3 % for a calibrated interval (binomial, p = 0.95).
// The intervals are exact for the logarithmic law and likelihood-ratio (F-calibrated) for the
// others, whose coverage is close to nominal at 40 samples with 0.1-band noise. So that an
// interval too wide to fail cannot pass, its mean half-width must match 1.96 times the spread of
// the estimates over the seeds within a factor 2 (the spread of 20 estimates is itself known to
// about 16 %).
TEST(CoarseningLaw, RecoversEachNoisyLawWithItsParametersInTheirIntervals) {
  const auto t = geometric(5, 2000, 40);
  for (const Truth& truth : truths) {
    int won = 0, a_covered = 0, b_covered = 0;
    std::vector<double> a_hat, b_hat, a_half, b_half;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const LawComparison c = compare_coarsening_laws(t, counts(truth, t, 0.1, seed));
      won += c.best().kind == truth.kind && c.decided;
      const LawFit& f = *std::find_if(c.fits.begin(), c.fits.end(), [&](const LawFit& g) { return g.kind == truth.kind; });
      a_covered += f.a_interval.contains(truth.a);
      b_covered += f.b_interval.contains(truth.b);
      a_hat.push_back(f.a);
      b_hat.push_back(f.b);
      a_half.push_back(0.5 * (f.a_interval.high - f.a_interval.low));
      b_half.push_back(0.5 * (f.b_interval.high - f.b_interval.low));
    }
    const auto mean = [](const std::vector<double>& v) {
      double m = 0;
      for (double x : v) m += x / static_cast<double>(v.size());
      return m;
    };
    const auto sd = [&](const std::vector<double>& v) {
      double m = mean(v), q = 0;
      for (double x : v) q += (x - m) * (x - m);
      return std::sqrt(q / static_cast<double>(v.size() - 1));
    };
    for (const auto& [half, hat] : {std::pair{&a_half, &a_hat}, std::pair{&b_half, &b_hat}}) {
      const double ratio = mean(*half) / (1.96 * sd(*hat));
      EXPECT_GT(ratio, 0.5) << law_name(truth.kind);
      EXPECT_LT(ratio, 2.0) << law_name(truth.kind);
    }
    EXPECT_GE(won, 18) << law_name(truth.kind);
    EXPECT_GE(a_covered, 15) << law_name(truth.kind);
    EXPECT_GE(b_covered, 15) << law_name(truth.kind);
    RecordProperty(std::string(law_name(truth.kind)) + "_won_a_b_covered_of_20",
                   std::to_string(won) + " " + std::to_string(a_covered) + " " + std::to_string(b_covered));
  }
}

// The logarithmic law's intervals are the textbook t intervals: at 5 samples on a known line with
// residuals +-1, t(0.975, 3) = 3.1824 times the standard errors.
TEST(CoarseningLaw, LogarithmicIntervalsAreTheExactTIntervals) {
  const std::vector<double> x = {0, 1, 2, 3, 4};
  const std::vector<double> r = {1, -1, 0, -1, 1};  // orthogonal to 1 and x: the fit stays a = 10, b = 2
  std::vector<double> t, n;
  for (std::size_t i = 0; i < x.size(); ++i) t.push_back(std::exp(x[i])), n.push_back(10 - 2 * x[i] + r[i]);
  const LawFit f = fit_law(LawKind::logarithmic, t, n);
  EXPECT_NEAR(f.a, 10, 1e-12);
  EXPECT_NEAR(f.b, 2, 1e-12);
  // sigma^2 = 4 / 3, sxx = 10, mean x = 2: se(b) = sqrt(4 / 30), se(a) = sqrt(4 / 3 (1 / 5 + 4 / 10)).
  const double tq = 3.182446305284263;
  EXPECT_NEAR(f.b_interval.high - 2, tq * std::sqrt(4.0 / 30), 1e-9);
  EXPECT_NEAR(10 - f.a_interval.low, tq * std::sqrt(4.0 / 3 * 0.6), 1e-9);
}

// A run's record: 21 frames over rotations 10 to 60 with two mergings (6, 5, then 4 bands). The
// three laws fit the two steps alike; none may be declared the law.
TEST(CoarseningLaw, TwoStepsAreIndistinguishable) {
  std::vector<double> t, n;
  for (int k = 0; k <= 20; ++k) {
    t.push_back(10 + 2.5 * k);
    n.push_back(t.back() < 27 ? 6 : t.back() < 45 ? 5 : 4);
  }
  const LawComparison c = compare_coarsening_laws(t, n);
  EXPECT_FALSE(c.decided);
  RecordProperty("runner_up_delta_aicc", std::to_string(c.delta(1)));
  RecordProperty("effective_samples", std::to_string(c.effective_samples));
}

TEST(CoarseningLaw, ConstantCountsGiveNoDecay) {
  const auto t = geometric(10, 1e4, 20);
  const std::vector<double> n(t.size(), 5.0);
  const LawFit f = fit_law(LawKind::logarithmic, t, n);
  EXPECT_NEAR(f.b, 0, 1e-12);
  EXPECT_NEAR(f.evaluate(1e6), 5, 1e-9);
}

TEST(CoarseningLaw, NamesRoundTripAndBadInputIsRefused) {
  for (const LawKind k : {LawKind::logarithmic, LawKind::power, LawKind::inverse_log}) EXPECT_EQ(law_kind(law_name(k)), k);
  EXPECT_THROW(law_kind("cubic"), std::invalid_argument);
  EXPECT_THROW(fit_coarsening_law({1, 2, 3, 4}, {4, 3, 2, 1}), std::invalid_argument);  // fewer than 5
  EXPECT_THROW(fit_coarsening_law({0, 1, 2, 3, 4}, {5, 4, 3, 2, 1}), std::invalid_argument);
  // Samples before `from` are left out.
  EXPECT_THROW(fit_coarsening_law({1, 2, 3, 4, 5, 6}, {6, 5, 4, 3, 2, 1}, 2.5), std::invalid_argument);
}

}  // namespace
}  // namespace drumseg::coupling
