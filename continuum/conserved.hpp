// The conserved Cahn-Hilliard-type operator that every model shares, on N cells of width dz:
//   du_i/dt = [ M_{i+1/2} (mu_{i+1} - mu_i) - M_{i-1/2} (mu_i - mu_{i-1}) ] / dz^2,  M = 0 at the walls,
//   mu_i    = g_i - xi^2 (u_{i+1} - 2 u_i + u_{i-1}) / dz^2,
// with ghost cells u_{-1} = u_0 + s dz and u_N = u_{N-1} + s dz, s = eta / xi the outward slope that
// the wall energy imposes. The face fluxes telescope, so sum_i du_i/dt = 0 to round-off whatever g
// and M are: mass is conserved exactly and the wall affinity injects none.
// The operator acts on field `field` of each cell (0: u; a second conserved field such as a core's
// content takes field 1 and the wall slope 0), and dg_dv couples it to field `coupled` of the same cell.
// Also the diffusion of a non-conserved field with zero slope at the walls (the angle, the core).
#pragma once

#include "continuum/model.hpp"

#include <vector>

namespace drumseg::continuum {

// What a model supplies for the operator's conserved field.
struct ConservedTerms {
  std::vector<double> g;          // local part of mu per cell
  std::vector<double> dg_du;      // dg_i/du_i
  std::vector<double> dg_dv;      // dg_i/dv_i for the coupled field; empty if none
  std::vector<double> mobility;   // M_{i+1/2} on the N-1 interior faces (D0 included)
  std::vector<double> dmob_left;  // dM_{i+1/2}/du_i; empty for a constant mobility
  std::vector<double> dmob_right; // dM_{i+1/2}/du_{i+1}
};

class ConservedOperator {
public:
  ConservedOperator(int stride, const Grid& grid, double xi, double wall_slope, int field = 0, int coupled = 1);
  // mu from g and the curvature of u.
  std::vector<double> chemical_potential(const double* y, const ConservedTerms& terms) const;
  void rate(const std::vector<double>& mu, const ConservedTerms& terms, double* ydot) const;
  void jacobian(const std::vector<double>& mu, const ConservedTerms& terms, JacobianSink& jac) const;
  // factor * d mu_i / dy into row `row`: for a term that reads mu locally (an exchange between fields).
  void potential_jacobian(int row, int i, const ConservedTerms& terms, double factor, JacobianSink& jac) const;

private:
  double dmu(const ConservedTerms& terms, int k, int j) const;  // d mu_k / d u_j, |k - j| <= 1

  int stride_, cells_, field_, coupled_;
  double dz_, xi2_, slope_;
};

// Face mobility D0 m(u_face), u_face the mean of the two cells: m = 1, or the degenerate
// m = (1 - u^2)_+ + floor that vanishes in pure bands.
void face_mobility(const double* y, int stride, int cells, double d0, bool degenerate, double floor,
                   ConservedTerms& terms);

// coefficient * (v_{i+1} - 2 v_i + v_{i-1}) / dz^2 with zero slope at the walls, for field `field`.
double neumann_diffusion(const double* y, int stride, int field, int cells, double dz, int i, double coefficient);
void neumann_diffusion_jacobian(int stride, int field, int cells, double dz, double coefficient, JacobianSink& jac);

}  // namespace drumseg::continuum
