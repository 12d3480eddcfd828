// Mass, the integral of c_small dz, is conserved to round-off by every model and integrator:
// the face fluxes telescope and the wall affinity injects nothing (continuum/conserved.hpp),
// and all three integrators preserve linear invariants (Newton corrections of BDF and DIRK and
// the RK4 stages are combinations of right-hand sides that each sum to zero).
#include "helpers.hpp"

#include "continuum/model_file.hpp"

#include <gtest/gtest.h>

namespace drumseg::continuum::test {

namespace {

struct Case {
  std::string model;
  std::map<std::string, double> parameters;
  Method method;
};

class MassConservation : public ::testing::TestWithParam<Case> {};

TEST_P(MassConservation, RelativeDriftBelowRoundOff) {
  const Case c = GetParam();
  auto m = make(c.model, {32, 16.0}, c.parameters);
  ModelFile file;
  file.grid = m->grid();
  file.initial.mean = 0.2;
  file.initial.noise = 0.3;
  SolverSettings s;
  s.method = c.method;
  std::vector<double> times;
  for (int k = 1; k <= 20; ++k) times.push_back(2.5 * k);
  double mass0 = 0, drift = 0;
  std::vector<double> cs(m->grid().cells);
  integrate(*m, initial_state(file, *m), 0.0, times, s, [&](double t, const std::vector<double>& y) {
    m->output_field(0, t, y.data(), cs.data());
    double mass = 0;
    for (double v : cs) mass += v * m->grid().dz();
    if (mass0 == 0) mass0 = mass;
    drift = std::max(drift, std::abs(mass - mass0) / mass0);
  });
  EXPECT_LT(drift, 1e-12);
}

std::vector<Case> cases() {
  const std::map<std::string, std::map<std::string, double>> models = {
      {"cahn_hilliard", {{"eta", 0.5}, {"degenerate_mobility", 1}}},
      {"aranson_tsimring", {{"eta", -0.4}, {"alpha", 3}, {"gamma", 0.05}, {"nu", 0.05}, {"theta0", 1.9}}},
      {"core_mediated", {{"eta", 0.3}, {"chi", 0.6}, {"core_lifetime", 30}}},
      {"radial_core", {{"eta", 0.3}, {"core_range", 1}, {"core_diffusivity", 1}}},
  };
  std::vector<Case> out;
  for (const auto& [name, p] : models)
    for (Method method : {Method::cvode, Method::arkode, Method::explicit_rk4}) out.push_back({name, p, method});
  return out;
}

INSTANTIATE_TEST_SUITE_P(EveryModelAndIntegrator, MassConservation, ::testing::ValuesIn(cases()),
                         [](const auto& info) {
                           return info.param.model + "_" + method_name(info.param.method);
                         });

}  // namespace

}  // namespace drumseg::continuum::test
