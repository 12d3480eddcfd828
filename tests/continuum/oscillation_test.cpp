// The example files' Aranson-Tsimring regimes: in the oscillating file the saturated pattern
// reverses sign every half period (neighbouring bands swing in antiphase), in the stationary
// file it keeps its sign.
#include "helpers.hpp"

#include "continuum/model_file.hpp"

#include <gtest/gtest.h>

namespace drumseg::continuum::test {

namespace {

// Correlation of the concentration deviations from the mean at two times.
double pattern_correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = a.size() / 2;
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ma += a[2 * i] / n;
    mb += b[2 * i] / n;
  }
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ab += (a[2 * i] - ma) * (b[2 * i] - mb);
    aa += (a[2 * i] - ma) * (a[2 * i] - ma);
    bb += (b[2 * i] - mb) * (b[2 * i] - mb);
  }
  return ab / std::sqrt(aa * bb);
}

// The pattern at t and half_period later.
double half_period_correlation(const std::string& file_name, double t, double half_period) {
  const ModelFile f = read_model_file(std::string(DRUMSEG_SOURCE_DIR) + "/examples/continuum/" + file_name);
  auto m = f.make_model();
  const auto tr = solve(*m, initial_state(f, *m), 0.0, {t, t + half_period}, f.solver);
  return pattern_correlation(tr.y[1], tr.y[2]);
}

TEST(AransonTsimringRegimes, OscillatingBandsReverseEveryHalfPeriod) {
  // The saturated oscillation's period is 11.6 rotations (saturated_oscillation_test.cpp); the
  // S end bands, which stay, keep the correlation above -1 (measured -0.63, -0.71, -0.81).
  for (double t : {30.0, 50.0, 70.0})
    EXPECT_LT(half_period_correlation("aranson_tsimring_oscillating.toml", t, 5.8), -0.5) << "t = " << t;
}

TEST(AransonTsimringRegimes, StationaryBandsKeepTheirSign) {
  // Merges reshape the stationary pattern (measured correlations 0.75-1.0) but never reverse it,
  // over half the period the linear theory gives its oscillating counterpart (~80 rotations).
  for (double t : {10.0, 20.0, 50.0, 100.0, 200.0})
    EXPECT_GT(half_period_correlation("aranson_tsimring_stationary.toml", t, 40), 0.5) << "t = " << t;
}

}  // namespace

}  // namespace drumseg::continuum::test
