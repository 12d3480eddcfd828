// The analytic banded Jacobians against central difference quotients of the right-hand side,
// at a random non-uniform state, with the wall affinity and (where offered) degenerate mobility.
#include "helpers.hpp"

#include <gtest/gtest.h>

#include <map>
#include <random>

namespace drumseg::continuum::test {

namespace {

class DenseSink final : public JacobianSink {
public:
  std::map<std::pair<int, int>, double> entries;
  void add(int row, int col, double value) override { entries[{row, col}] += value; }
};

struct JacCase {
  std::string model;
  std::map<std::string, double> parameters;
};

class AnalyticJacobian : public ::testing::TestWithParam<JacCase> {};

TEST_P(AnalyticJacobian, MatchesDifferenceQuotientsWithinTheBand) {
  const JacCase c = GetParam();
  auto m = make(c.model, {24, 6.0}, c.parameters);
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> dist(-0.9, 0.9);
  std::vector<double> y(m->size());
  for (double& v : y) v = dist(gen);
  const double t = 3.0;
  DenseSink jac;
  m->jacobian(t, y.data(), jac);
  // A central quotient with h = 1e-6 has truncation error ~ h^2 |f'''| and round-off ~ eps |f| / h;
  // both are below 1e-6 of the largest entries (|f| ~ |J| dz^... ~ 1e3 here).
  const double h = 1e-6;
  const int n = m->size(), band = m->bandwidth();
  std::vector<double> fp(n), fm(n);
  double largest = 0;
  for (const auto& [rc, v] : jac.entries) largest = std::max(largest, std::abs(v));
  for (int col = 0; col < n; ++col) {
    std::vector<double> yp = y, ym = y;
    yp[col] += h;
    ym[col] -= h;
    m->rhs(t, yp.data(), fp.data());
    m->rhs(t, ym.data(), fm.data());
    for (int row = 0; row < n; ++row) {
      const double dq = (fp[row] - fm[row]) / (2 * h);
      const auto it = jac.entries.find({row, col});
      const double analytic = it == jac.entries.end() ? 0.0 : it->second;
      if (std::abs(row - col) > band) {
        EXPECT_EQ(dq, 0.0) << "outside the band at " << row << ", " << col;
      }
      EXPECT_NEAR(analytic, dq, 1e-6 * largest) << c.model << " at (" << row << ", " << col << ")";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Models, AnalyticJacobian,
    ::testing::Values(JacCase{"cahn_hilliard", {{"eta", 0.4}, {"D0", 0.8}, {"xi", 0.7}}},
                      JacCase{"cahn_hilliard", {{"eta", -0.3}, {"degenerate_mobility", 1}, {"mobility_floor", 0.05}}},
                      JacCase{"aranson_tsimring", {{"eta", 0.2}, {"alpha", 3}, {"gamma", 0.3}, {"nu", 0.4}, {"theta0", 1.5}}},
                      JacCase{"aranson_tsimring", {{"eta", 0.2}, {"alpha", -0.4}, {"gamma", 0.3}, {"theta0", 1.5},
                                                   {"angle_flux", -0.7}}},
                      JacCase{"core_mediated", {{"eta", 0.5}, {"chi", 0.6}, {"core_range", 2}, {"core_lifetime", 10}}},
                      JacCase{"core_mediated", {{"degenerate_mobility", 1}, {"chi", 0.6}, {"core_lifetime", 10}}},
                      JacCase{"radial_core", {{"eta", 0.4}, {"chi", 0.8}, {"core_range", 1.5}, {"core_fraction", 0.4}, {"core_diffusivity", 2}}},
                      JacCase{"radial_core", {{"degenerate_mobility", 0}, {"beta", 3}, {"exchange_rate", 2.5}, {"core_excess", -0.1}, {"core_diffusivity", 2}}}));

}  // namespace

}  // namespace drumseg::continuum::test
