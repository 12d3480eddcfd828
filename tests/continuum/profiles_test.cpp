// Stationary profiles and spatial accuracy: the Cahn-Hilliard interface against its tanh
// profile, the end bands that the wall affinity selects, and second-order convergence of the
// finite-volume scheme against a fine-grid reference.
#include "helpers.hpp"

#include "continuum/model_file.hpp"

#include <gtest/gtest.h>

namespace drumseg::continuum::test {

namespace {

// Max error of the relaxed step against u = tanh((z - L/2) / (sqrt(2) xi)).
double tanh_error(int cells) {
  const double xi = 1.0, length = 32.0;
  auto m = make("cahn_hilliard", {cells, length}, {{"xi", xi}});
  ModelFile file;
  file.grid = m->grid();
  file.initial.shape = Shape::step;
  file.initial.amplitude = 1.0;
  const auto y = solve(*m, initial_state(file, *m), 0.0, {200.0}, tight_cvode()).y.back();
  double err = 0;
  for (int i = 0; i < cells; ++i)
    err = std::max(err, std::abs(y[i] - std::tanh((m->grid().centre(i) - length / 2) / (std::sqrt(2.0) * xi))));
  return err;
}

TEST(CahnHilliardInterface, RelaxesToTheTanhProfileAtSecondOrder) {
  // The interface relaxes on the time scale xi^2/D0 = 1; at t = 200 it is stationary, and the
  // walls 16 xi away perturb it by exp(-sqrt(2) 16) ~ 1e-10. What is left is the scheme's O(dz^2)
  // error: it must fall 4x per halving of dz (3.5x allows for higher-order terms), and at
  // dz = xi/8 be below the estimate dz^2 |u'''| / 12 ~ 1e-3 of the second difference.
  const double coarse = tanh_error(128), fine = tanh_error(256);
  EXPECT_GT(coarse / fine, 3.5) << coarse << " " << fine;
  EXPECT_LT(fine, 1e-3);
}

struct WallCase {
  std::string model;
  double eta;
};

class WallAffinity : public ::testing::TestWithParam<WallCase> {};

TEST_P(WallAffinity, EndBandsAreOfThePreferredSpecies) {
  const WallCase c = GetParam();
  std::map<std::string, double> p = {{"eta", c.eta}};
  if (c.model == "aranson_tsimring") p.insert({{"alpha", 1}, {"gamma", 1}, {"theta0", 1.0}});
  if (c.model == "core_mediated") p.insert({{"chi", 0.5}, {"core_lifetime", 1e9}});
  auto m = make(c.model, {128, 32.0}, p);
  ModelFile file;
  file.grid = m->grid();
  file.initial.noise = 0.01;
  SolverSettings s;
  const auto y = solve(*m, initial_state(file, *m), 0.0, {100.0}, s).y.back();
  const int nf = m->fields(), last = nf * (m->grid().cells - 1);
  // Saturated bands sit near u = +-1; an end band of the preferred species is beyond half of that.
  const double side = c.eta > 0 ? 1 : -1;
  EXPECT_GT(side * y[0], 0.5);
  EXPECT_GT(side * y[last], 0.5);
}

INSTANTIATE_TEST_SUITE_P(BothSigns, WallAffinity,
                         ::testing::Values(WallCase{"cahn_hilliard", 0.5}, WallCase{"cahn_hilliard", -0.5},
                                           WallCase{"aranson_tsimring", 0.5}, WallCase{"aranson_tsimring", -0.5},
                                           WallCase{"core_mediated", 0.5}, WallCase{"core_mediated", -0.5}));

// The conserved field at t = 4 from a smooth start, on `cells` cells.
std::vector<double> smooth_solution(const std::string& model, int cells) {
  std::map<std::string, double> p = {{"eta", 0.3}};
  if (model == "aranson_tsimring") p.insert({{"alpha", 3}, {"gamma", 0.05}, {"nu", 0.05}, {"theta0", 1.9}});
  if (model == "core_mediated") p.insert({{"chi", 0.6}, {"core_lifetime", 20}});
  auto m = make(model, {cells, 16.0}, p);
  std::vector<double> u(cells);
  for (int i = 0; i < cells; ++i) {
    const double z = m->grid().centre(i);
    u[i] = 0.1 + 0.5 * std::cos(2 * M_PI * z / 16) + 0.3 * std::cos(3 * M_PI * z / 16);
  }
  std::vector<double> y(m->size());
  m->state_from_profile(u, y);
  const auto end = solve(*m, y, 0.0, {4.0}, tight_cvode()).y.back();
  std::vector<double> c(cells);
  for (int i = 0; i < cells; ++i) c[i] = end[m->fields() * i];
  return c;
}

// Max difference from the reference at the coarse cell centres; each lies midway between two
// reference cells (the ratio of cell counts is even), whose mean is second-order accurate there.
double error_against(const std::vector<double>& coarse, const std::vector<double>& reference) {
  const std::size_t r = reference.size() / coarse.size();
  double err = 0;
  for (std::size_t i = 0; i < coarse.size(); ++i) {
    const std::size_t j = i * r + r / 2;
    err = std::max(err, std::abs(coarse[i] - 0.5 * (reference[j - 1] + reference[j])));
  }
  return err;
}

class SpatialOrder : public ::testing::TestWithParam<std::string> {};

TEST_P(SpatialOrder, IsSecondOrderAgainstAFineGrid) {
  const auto reference = smooth_solution(GetParam(), 1024);
  const double e32 = error_against(smooth_solution(GetParam(), 32), reference);
  const double e64 = error_against(smooth_solution(GetParam(), 64), reference);
  const double e128 = error_against(smooth_solution(GetParam(), 128), reference);
  const double order_coarse = std::log2(e32 / e64), order_fine = std::log2(e64 / e128);
  // The scheme is second order in dz (central differences, ghost cells at the faces); the
  // reference's own error is 1/64 of the 128-cell grid's and does not bias the fine estimate.
  EXPECT_NEAR(order_fine, 2.0, 0.15) << e32 << " " << e64 << " " << e128 << " coarse order " << order_coarse;
}

INSTANTIATE_TEST_SUITE_P(Models, SpatialOrder, ::testing::Values("cahn_hilliard", "aranson_tsimring", "core_mediated"));

}  // namespace

}  // namespace drumseg::continuum::test
