// Shared by the continuum tests: models with chosen parameters, single-mode states, and the
// measurement of a mode's growth rate from the integrated solution.
#pragma once

#include "continuum/integrate.hpp"
#include "continuum/registry.hpp"

#include <complex>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace drumseg::continuum::test {

inline std::unique_ptr<Model> make(const std::string& name, Grid grid, const std::map<std::string, double>& p) {
  auto m = make_model(name, grid);
  for (const auto& [k, v] : p) m->set_parameter(k, v);
  return m;
}

// The conserved field mean + amplitude cos(k z_i) with k = mode pi / length (a no-flux eigenmode of
// the discrete operators), the other fields at their local equilibrium plus half that mode, so
// that both of a two-field mode's eigenvectors are excited even when the fields decouple.
inline std::vector<double> mode_state(const Model& m, double mean, int mode, double amplitude) {
  const Grid& g = m.grid();
  std::vector<double> u(g.cells);
  for (int i = 0; i < g.cells; ++i) u[i] = mean + amplitude * std::cos(mode * M_PI * g.centre(i) / g.length);
  std::vector<double> y(m.size());
  m.state_from_profile(u, y);
  for (int i = 0; i < g.cells && m.fields() > 1; ++i) y[m.fields() * i + 1] += 0.5 * (u[i] - mean);
  return y;
}

// (2/N) sum_i (y_{f,i} - mean_f) cos(k z_i): the mode's amplitude in field f.
inline double mode_amplitude(const Model& m, const std::vector<double>& y, int field, int mode) {
  const Grid& g = m.grid();
  const int nf = m.fields();
  double mean = 0, a = 0;
  for (int i = 0; i < g.cells; ++i) mean += y[nf * i + field] / g.cells;
  for (int i = 0; i < g.cells; ++i)
    a += (y[nf * i + field] - mean) * std::cos(mode * M_PI * g.centre(i) / g.length);
  return 2 * a / g.cells;
}

inline SolverSettings tight_cvode() {
  SolverSettings s;
  s.rtol = 1e-10;
  s.atol = 1e-16;  // the modes start at 1e-6: the absolute tolerance must not truncate them
  return s;
}

// The growth rate (real part) and angular frequency of the mode's fastest-growing eigenvalue,
// measured from three states dt apart: for one field the ratio of amplitudes, for two fields
// the 2x2 propagator M = [X1 X2][X0 X1]^-1 of the (field 0, field 1) amplitudes, whose
// eigenvalues are exp(lambda dt).
inline std::complex<double> measured_rate(Model& m, const std::vector<double>& y0, int mode, double dt) {
  const Trajectory tr = solve(m, y0, 0.0, {dt, 2 * dt}, tight_cvode());
  if (m.fields() == 1)
    return std::log(mode_amplitude(m, tr.y[1], 0, mode) / mode_amplitude(m, tr.y[0], 0, mode)) / dt;
  double x[3][2];
  for (int j = 0; j < 3; ++j)
    for (int f = 0; f < 2; ++f) x[j][f] = mode_amplitude(m, tr.y[j], f, mode);
  // A = [X0 X1] (columns), B = [X1 X2]; M = B A^-1.
  const double det = x[0][0] * x[1][1] - x[1][0] * x[0][1];
  const double inv[2][2] = {{x[1][1] / det, -x[1][0] / det}, {-x[0][1] / det, x[0][0] / det}};
  double mm[2][2];
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) mm[r][c] = x[1][r] * inv[0][c] + x[2][r] * inv[1][c];
  const double tr2 = mm[0][0] + mm[1][1], dm = mm[0][0] * mm[1][1] - mm[0][1] * mm[1][0];
  const std::complex<double> root = std::sqrt(std::complex<double>(tr2 * tr2 / 4 - dm));
  const std::complex<double> l1 = tr2 / 2 + root, l2 = tr2 / 2 - root;
  const std::complex<double> big = std::abs(l1) >= std::abs(l2) ? l1 : l2;
  return std::log(big) / dt;
}

// The eigenvalue with the larger real part of [[a, b], [c, d]].
inline std::complex<double> leading_eigenvalue(double a, double b, double c, double d) {
  const std::complex<double> root = std::sqrt(std::complex<double>((a - d) * (a - d) / 4 + b * c));
  return (a + d) / 2 + (root.real() >= 0 ? root : -root);
}

}  // namespace drumseg::continuum::test
