#include "continuum/conserved.hpp"

#include <cmath>

namespace drumseg::continuum {

ConservedOperator::ConservedOperator(int stride, const Grid& grid, double xi, double wall_slope, int field, int coupled)
    : stride_(stride), cells_(grid.cells), field_(field), coupled_(coupled), dz_(grid.dz()), xi2_(xi * xi),
      slope_(wall_slope) {}

std::vector<double> ConservedOperator::chemical_potential(const double* y, const ConservedTerms& t) const {
  const int n = cells_;
  std::vector<double> mu(n);
  const double c = xi2_ / (dz_ * dz_);
  for (int i = 0; i < n; ++i) {
    const double u = y[stride_ * i + field_];
    const double left = i > 0 ? y[stride_ * (i - 1) + field_] : u + slope_ * dz_;
    const double right = i < n - 1 ? y[stride_ * (i + 1) + field_] : u + slope_ * dz_;
    mu[i] = t.g[i] - c * (right - 2 * u + left);
  }
  return mu;
}

void ConservedOperator::rate(const std::vector<double>& mu, const ConservedTerms& t, double* ydot) const {
  const double inv = 1 / (dz_ * dz_);
  for (int i = 0; i < cells_; ++i) {
    const double up = i < cells_ - 1 ? t.mobility[i] * (mu[i + 1] - mu[i]) : 0.0;
    const double down = i > 0 ? t.mobility[i - 1] * (mu[i] - mu[i - 1]) : 0.0;
    ydot[stride_ * i + field_] = (up - down) * inv;
  }
}

// The curvature stencil; a wall cell's ghost follows it, so its diagonal is c, not 2c.
double ConservedOperator::dmu(const ConservedTerms& t, int k, int j) const {
  const double c = xi2_ / (dz_ * dz_);
  if (j == k) return t.dg_du[k] + ((k == 0 || k == cells_ - 1) ? c : 2 * c);
  return -c;
}

void ConservedOperator::potential_jacobian(int row, int i, const ConservedTerms& t, double factor,
                                           JacobianSink& jac) const {
  for (int j = i - 1; j <= i + 1; ++j)
    if (j >= 0 && j < cells_) jac.add(row, stride_ * j + field_, factor * dmu(t, i, j));
  if (!t.dg_dv.empty()) jac.add(row, stride_ * i + coupled_, factor * t.dg_dv[i]);
}

void ConservedOperator::jacobian(const std::vector<double>& mu, const ConservedTerms& t,
                                 JacobianSink& jac) const {
  const int n = cells_;
  const double inv = 1 / (dz_ * dz_);
  const bool variable = !t.dmob_left.empty();
  auto at = [&](int cell) { return stride_ * cell + field_; };
  for (int i = 0; i < n; ++i) {
    const double m_up = i < n - 1 ? t.mobility[i] : 0.0;
    const double m_down = i > 0 ? t.mobility[i - 1] : 0.0;
    for (int k = i - 1; k <= i + 1; ++k) {
      if (k < 0 || k >= n) continue;
      const double g_ik = (k == i ? -(m_up + m_down) : (k > i ? m_up : m_down)) * inv;
      potential_jacobian(at(i), k, t, g_ik, jac);
    }
    if (!variable) continue;
    if (i < n - 1) {
      const double d = (mu[i + 1] - mu[i]) * inv;
      jac.add(at(i), at(i), t.dmob_left[i] * d);
      jac.add(at(i), at(i + 1), t.dmob_right[i] * d);
    }
    if (i > 0) {
      const double d = -(mu[i] - mu[i - 1]) * inv;
      jac.add(at(i), at(i - 1), t.dmob_left[i - 1] * d);
      jac.add(at(i), at(i), t.dmob_right[i - 1] * d);
    }
  }
}

void face_mobility(const double* y, int stride, int cells, double d0, bool degenerate, double floor,
                   ConservedTerms& t) {
  t.mobility.assign(cells - 1, d0);
  if (!degenerate) {
    t.dmob_left.clear();
    t.dmob_right.clear();
    return;
  }
  t.dmob_left.assign(cells - 1, 0.0);
  t.dmob_right.assign(cells - 1, 0.0);
  for (int i = 0; i < cells - 1; ++i) {
    const double u = 0.5 * (y[stride * i] + y[stride * (i + 1)]);
    const double inside = 1 - u * u;
    t.mobility[i] = d0 * (std::max(inside, 0.0) + floor);
    // d/du_i of m(u_face) is m'(u_face) / 2; m' = -2 u inside the plateaux, 0 beyond them.
    const double slope = inside > 0 ? -d0 * u : 0.0;
    t.dmob_left[i] = slope;
    t.dmob_right[i] = slope;
  }
}

double neumann_diffusion(const double* y, int stride, int field, int cells, double dz, int i,
                         double coefficient) {
  const double v = y[stride * i + field];
  const double left = i > 0 ? y[stride * (i - 1) + field] : v;
  const double right = i < cells - 1 ? y[stride * (i + 1) + field] : v;
  return coefficient * (right - 2 * v + left) / (dz * dz);
}

void neumann_diffusion_jacobian(int stride, int field, int cells, double dz, double coefficient,
                                JacobianSink& jac) {
  const double c = coefficient / (dz * dz);
  for (int i = 0; i < cells; ++i) {
    const int row = stride * i + field;
    double diag = 0;
    if (i > 0) {
      jac.add(row, row - stride, c);
      diag -= c;
    }
    if (i < cells - 1) {
      jac.add(row, row + stride, c);
      diag -= c;
    }
    jac.add(row, row, diag);
  }
}

}  // namespace drumseg::continuum
