// Linear growth of single Fourier modes against the analytic dispersion relations of
// docs/models.md. The modes cos(k z), k = n pi / L, are exact eigenvectors of the discrete
// no-flux operators, so the only differences from theory are the discretisation of k^2 (on
// these grids, dz = L/512, the relative change of k^2 is (k dz)^2 / 12 < 5e-4, which moves the
// rates below 0.3 %) and the time integration (rtol 1e-10). The bound is the 1 %.
#include "helpers.hpp"

#include <gtest/gtest.h>

namespace drumseg::continuum::test {

namespace {

constexpr double kTolerance = 0.01;
constexpr double kAmplitude = 1e-6;  // deep in the linear regime: nonlinear terms ~ 1e-12
const Grid kGrid{512, 32.0};

double wavenumber(int mode) { return mode * M_PI / kGrid.length; }

struct ChCase {
  double u0;
  int mode;
  bool degenerate;
};

class CahnHilliardDispersion : public ::testing::TestWithParam<ChCase> {};

TEST_P(CahnHilliardDispersion, GrowthRateMatchesTheory) {
  const ChCase c = GetParam();
  const double d0 = 0.7, xi = 1.3, floor = 0.01;
  auto m = make("cahn_hilliard", kGrid, {{"D0", d0}, {"xi", xi}, {"degenerate_mobility", c.degenerate ? 1 : 0},
                                         {"mobility_floor", floor}});
  const double k2 = std::pow(wavenumber(c.mode), 2);
  const double mobility = c.degenerate ? 1 - c.u0 * c.u0 + floor : 1.0;
  const double theory = d0 * mobility * k2 * ((1 - 3 * c.u0 * c.u0) - xi * xi * k2);
  const double measured = measured_rate(*m, mode_state(*m, c.u0, c.mode, kAmplitude), c.mode, 1.0).real();
  EXPECT_NEAR(measured, theory, kTolerance * std::abs(theory)) << "k = " << wavenumber(c.mode);
}

// Unstable (k < k_c) and stable (k > k_c) modes, a symmetric and an asymmetric mixture, and the
// degenerate mobility.
INSTANTIATE_TEST_SUITE_P(Modes, CahnHilliardDispersion,
                         ::testing::Values(ChCase{0.0, 4, false}, ChCase{0.0, 12, false}, ChCase{0.3, 4, false},
                                           ChCase{0.3, 10, false}, ChCase{0.2, 4, true}, ChCase{0.2, 12, true}));

struct AtCase {
  double c0, gamma;
  int mode;
  bool oscillating;
  double angle_flux = 0;
};

class AransonTsimringDispersion : public ::testing::TestWithParam<AtCase> {};

TEST_P(AransonTsimringDispersion, GrowthRateAndFrequencyMatchTheory) {
  const AtCase c = GetParam();
  const double alpha = 3, nu = 0.05, tau = 1, theta_c = 0.2, d0 = 1, xi = 1;
  // theta0 so that the quench theta_bar - theta_c of the mixture is tau.
  const double theta0 = theta_c + tau - alpha * c.c0;
  auto m = make("aranson_tsimring", kGrid, {{"D0", d0}, {"xi", xi}, {"alpha", alpha}, {"gamma", c.gamma}, {"nu", nu},
                                            {"theta_c", theta_c}, {"theta0", theta0}, {"angle_flux", c.angle_flux}});
  const double k2 = std::pow(wavenumber(c.mode), 2);
  const double coupling = (d0 * c.c0 - c.angle_flux * (1 - c.c0 * c.c0)) * k2;
  const std::complex<double> theory = leading_eigenvalue(d0 * k2 * (tau - 3 * c.c0 * c.c0 - xi * xi * k2), coupling,
                                                         c.gamma * alpha, -(c.gamma + nu * k2));
  ASSERT_EQ(std::abs(theory.imag()) > 0, c.oscillating) << "the case is not in the regime it claims";
  // Sample well inside half a period so that the propagator's eigenvalue has an unambiguous phase.
  const double dt = c.oscillating ? 1.0 / std::abs(theory.imag()) : 1.0;
  const std::complex<double> measured = measured_rate(*m, mode_state(*m, c.c0, c.mode, kAmplitude), c.mode, dt);
  EXPECT_NEAR(measured.real(), theory.real(), kTolerance * std::abs(theory.real()));
  EXPECT_NEAR(std::abs(measured.imag()), std::abs(theory.imag()), kTolerance * std::abs(theory.imag()) + 1e-12);
}

// Hopf: asymmetric mixture with alpha c0 < 0 and slow angle relaxation (growing oscillation at
// n = 6, decaying real modes at n = 12); stationary: alpha c0 > 0, faster relaxation (growing at
// n = 5, decaying at n = 16). With the angle flux (kappa alpha = 1.5 > 0): Hopf at equal volumes
// (c0 = 0, growing at n = 6, decaying oscillation at n = 10) and off them (c0 = 0.3, n = 10, decaying),
// where the mobility 1 - c0^2 enters.
INSTANTIATE_TEST_SUITE_P(Regimes, AransonTsimringDispersion,
                         ::testing::Values(AtCase{-0.3, 0.05, 6, true}, AtCase{-0.3, 0.05, 12, false},
                                           AtCase{0.2, 0.5, 5, false}, AtCase{0.2, 0.5, 16, false},
                                           AtCase{0.0, 0.05, 6, true, 0.5}, AtCase{0.0, 0.05, 10, true, 0.5},
                                           AtCase{0.3, 0.05, 10, true, 0.5}));

TEST(AransonTsimringDispersion, HopfModeGrowsWhileOscillating) {
  // The regime check itself: at n = 6 the theory gives a growing oscillation (sigma > 0, Omega > 0).
  const double k2 = std::pow(wavenumber(6), 2), c0 = -0.3;
  const auto l = leading_eigenvalue(k2 * (1 - 3 * c0 * c0 - k2), c0 * k2, 0.05 * 3, -(0.05 + 0.05 * k2));
  EXPECT_GT(l.real(), 0);
  EXPECT_GT(std::abs(l.imag()), 0);
}

struct CoreCase {
  double chi;
  int mode;
};

class CoreMediatedDispersion : public ::testing::TestWithParam<CoreCase> {};

TEST_P(CoreMediatedDispersion, GrowthRateMatchesTheory) {
  const CoreCase c = GetParam();
  const double beta = 1.5, range = 3, exchange = 2, u0 = 0.1;
  // A lifetime so long that the core presence a(t) = 1 - (t/lifetime)^2 is 1 to 1e-16 over the test.
  auto m = make("core_mediated", kGrid, {{"chi", c.chi}, {"beta", beta}, {"core_range", range},
                                         {"exchange_rate", exchange}, {"core_lifetime", 1e9}});
  const double k2 = std::pow(wavenumber(c.mode), 2);
  const std::complex<double> theory = leading_eigenvalue(-k2 * (3 * u0 * u0 - 1 + k2), k2 * c.chi, exchange * c.chi,
                                                         -exchange * beta * (1 + range * range * k2));
  const std::complex<double> measured = measured_rate(*m, mode_state(*m, u0, c.mode, kAmplitude), c.mode, 0.5);
  EXPECT_NEAR(measured.real(), theory.real(), kTolerance * std::abs(theory.real()));
  EXPECT_NEAR(measured.imag(), 0.0, 1e-9);
}

// chi = 0 is Cahn-Hilliard; the core shifts the unstable band to longer waves and destabilises
// modes that Cahn-Hilliard damps only weakly.
INSTANTIATE_TEST_SUITE_P(Modes, CoreMediatedDispersion,
                         ::testing::Values(CoreCase{0.0, 4}, CoreCase{0.8, 2}, CoreCase{0.8, 4}, CoreCase{0.8, 12}));

// radial_core about a uniform shell u0 and its core in exchange equilibrium w0: with
// H = [[3 u0^2 - 1 + xi^2 k^2, -r chi], [-chi, beta (1 + l_c^2 k^2)]] (d mu / d(u, w)) and the
// transport and exchange K = [[D0 m0 k^2 + Gamma / (1 - f), -Gamma / (1 - f)], [-Gamma / f, D_c w0 k^2 + Gamma / f]],
// A(k) = -K H (docs/models.md). Constant shell mobility (m0 = 1), so that the mobilities are the
// theory's exactly; the core's D0 * floor is part of its mobility. Sampled 0.1 rotation apart, so
// that at n = 20 the faster eigenvector (rate -90) is still resolved above atol.
TEST(RadialCoreDispersion, GrowthRateMatchesTheory) {
  const double chi = 0.8, beta = 2, range = 1.5, wr = 0.3, exchange = 0.5, dc = 3, f = 0.3, floor = 0.01, u0 = 0.1;
  for (int mode : {2, 8, 20}) {
    auto m = make("radial_core", kGrid, {{"chi", chi}, {"beta", beta}, {"core_range", range}, {"core_excess", wr},
                                         {"exchange_rate", exchange}, {"core_diffusivity", dc}, {"core_fraction", f},
                                         {"degenerate_mobility", 0}, {"mobility_floor", floor}});
    const double k2 = std::pow(wavenumber(mode), 2), r = f / (1 - f);
    const double w0 = (u0 * u0 * u0 - u0 + chi * u0 + beta * wr) / (beta + r * chi);
    const double h[2][2] = {{3 * u0 * u0 - 1 + k2, -r * chi}, {-chi, beta * (1 + range * range * k2)}};
    const double k[2][2] = {{k2 + exchange / (1 - f), -exchange / (1 - f)},
                            {-exchange / f, (dc * w0 + floor) * k2 + exchange / f}};
    double a[2][2];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) a[i][j] = -(k[i][0] * h[0][j] + k[i][1] * h[1][j]);
    const std::complex<double> theory = leading_eigenvalue(a[0][0], a[0][1], a[1][0], a[1][1]);
    const std::complex<double> measured = measured_rate(*m, mode_state(*m, u0, mode, kAmplitude), mode, 0.1);
    EXPECT_NEAR(measured.real(), theory.real(), kTolerance * std::abs(theory.real())) << "mode " << mode;
    EXPECT_NEAR(measured.imag(), 0.0, 1e-9) << "mode " << mode;
  }
}

}  // namespace

}  // namespace drumseg::continuum::test
