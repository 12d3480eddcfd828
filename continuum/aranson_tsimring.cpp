// aranson_tsimring: the concentration c coupled to the dynamic angle of repose theta (after
// Aranson & Tsimring, PRL 82, 4643 (1999); the equations are a reconstruction, docs/models.md).
//   dc/dt     = D0 d^2/dz^2 [ -(theta - theta_c) c + c^3 - xi^2 d^2c/dz^2 ] + d/dz [ kappa (1 - c^2)_+ dtheta/dz ],
//   dtheta/dt = nu d^2theta/dz^2 - gamma (theta - theta0 - alpha c),
//   walls: no flux of c, the wall affinity xi dc/dn = eta, dtheta/dn = 0.
// The kappa term (angle_flux, 0 by default) is the species' relative flux along the angle gradient
// in the flowing layer, which needs both species present ((1 - c^2) = 4 phi_S phi_L); with
// kappa alpha > 0 it is a mixing flux that lags the composition by 1/gamma.
// theta is the angle in units of angle_unit radians. Linear modes cos(k z) about c0 and
// theta_bar = theta0 + alpha c0 evolve with
//   A(k) = [ D0 k^2 (tau - 3 c0^2 - xi^2 k^2)   (D0 c0 - kappa (1 - c0^2)) k^2 ;  gamma alpha   -(gamma + nu k^2) ],
// tau = theta_bar - theta_c: stationary bands when det A < 0, oscillating bands (Hopf) when the
// eigenvalues are complex with a positive real part, which needs alpha (c0 - kappa (1 - c0^2) / D0) < 0
// and slow gamma: an asymmetric mixture, or at equal volumes the lagged mixing flux.
#include "continuum/conserved.hpp"
#include "continuum/registry.hpp"

#include <algorithm>
#include <utility>

namespace drumseg::continuum {

namespace {

enum Index { kThetaC = kCommonParameters, kTheta0, kAlpha, kGamma, kNu, kAngleUnit, kAngleFlux };
constexpr int kC = 0, kTheta = 1;

std::vector<Parameter> parameters() {
  using R = Parameter::Rule;
  std::vector<Parameter> list = common_parameters();
  list.push_back({"theta_c", 0.0, R::any, "angle_unit", "critical angle: the mixture segregates where theta > theta_c"});
  list.push_back({"theta0", 1.0, R::any, "angle_unit", "angle of the symmetric mixture at this rotation rate"});
  list.push_back({"alpha", 0.0, R::any, "angle_unit", "d theta_eq / dc: how the angle follows the composition"});
  list.push_back({"gamma", 1.0, R::positive, "1/rotation", "relaxation rate of the angle"});
  list.push_back({"nu", 0.0, R::non_negative, "m^2/rotation", "axial diffusivity of the angle"});
  list.push_back({"angle_unit", 1.0, R::positive, "rad", "the angle theta = 1 in radians (for /fields/angle)"});
  list.push_back({"angle_flux", 0.0, R::any, "m^2/rotation",
                  "kappa: relative flux of the species along the angle gradient, kappa (1 - c^2) dtheta/dz"});
  return list;
}

class AransonTsimring final : public Model {
public:
  explicit AransonTsimring(const Grid& grid) : Model(grid, parameters()) {}
  std::string_view name() const override { return "aranson_tsimring"; }
  int fields() const override { return 2; }
  // The c row reaches c two cells away (4 unknowns) through mu's curvature.
  int bandwidth() const override { return 4; }

  void rhs(double, const double* y, double* ydot) const override {
    const ConservedTerms t = terms(y);
    const ConservedOperator op = conserved();
    op.rate(op.chemical_potential(y, t), t, ydot);
    const int n = grid().cells;
    if (p(kAngleFlux) != 0) add_angle_flux(y, ydot);
    for (int i = 0; i < n; ++i)
      ydot[2 * i + kTheta] = neumann_diffusion(y, 2, kTheta, n, grid().dz(), i, p(kNu)) -
                             p(kGamma) * (y[2 * i + kTheta] - p(kTheta0) - p(kAlpha) * y[2 * i + kC]);
  }

  void jacobian(double, const double* y, JacobianSink& jac) const override {
    const ConservedTerms t = terms(y);
    const ConservedOperator op = conserved();
    op.jacobian(op.chemical_potential(y, t), t, jac);
    const int n = grid().cells;
    if (p(kAngleFlux) != 0) angle_flux_jacobian(y, jac);
    neumann_diffusion_jacobian(2, kTheta, n, grid().dz(), p(kNu), jac);
    for (int i = 0; i < n; ++i) {
      jac.add(2 * i + kTheta, 2 * i + kTheta, -p(kGamma));
      jac.add(2 * i + kTheta, 2 * i + kC, p(kGamma) * p(kAlpha));
    }
  }

  void state_from_profile(std::span<const double> c, std::span<double> y) const override {
    for (std::size_t i = 0; i < c.size(); ++i) {
      y[2 * i + kC] = c[i];
      y[2 * i + kTheta] = p(kTheta0) + p(kAlpha) * c[i];
    }
  }

  std::vector<OutputField> output_fields() const override {
    std::vector<OutputField> f = Model::output_fields();
    f.push_back({"angle", "rad"});
    return f;
  }

  void output_field(int which, double t, const double* y, double* out) const override {
    if (which == 0) return Model::output_field(which, t, y, out);
    for (int i = 0; i < grid().cells; ++i) out[i] = p(kAngleUnit) * y[2 * i + kTheta];
  }

private:
  // The face mobility (1 - c_f^2)_+ of the angle flux, c_f the mean of the face's two cells, and its
  // derivative with respect to either cell (-c_f inside, 0 where the clamp holds).
  static double flux_mobility(double c_face) { return std::max(1 - c_face * c_face, 0.0); }
  static double flux_mobility_slope(double c_face) { return 1 - c_face * c_face > 0 ? -c_face : 0.0; }

  // Face fluxes F_{i+1/2} = kappa m (theta_{i+1} - theta_i) / dz on the interior faces; the walls
  // carry none, so the term conserves mass like the rest.
  void add_angle_flux(const double* y, double* ydot) const {
    const int n = grid().cells;
    const double dz = grid().dz(), kappa = p(kAngleFlux);
    for (int i = 0; i + 1 < n; ++i) {
      const double c_face = 0.5 * (y[2 * i + kC] + y[2 * (i + 1) + kC]);
      const double flux = kappa * flux_mobility(c_face) * (y[2 * (i + 1) + kTheta] - y[2 * i + kTheta]) / dz;
      ydot[2 * i + kC] += flux / dz;
      ydot[2 * (i + 1) + kC] -= flux / dz;
    }
  }

  void angle_flux_jacobian(const double* y, JacobianSink& jac) const {
    const int n = grid().cells;
    const double dz = grid().dz(), k = p(kAngleFlux) / (dz * dz);
    for (int i = 0; i + 1 < n; ++i) {
      const int left = 2 * i, right = 2 * (i + 1);
      const double c_face = 0.5 * (y[left + kC] + y[right + kC]);
      const double m = flux_mobility(c_face), dtheta = y[right + kTheta] - y[left + kTheta];
      // d flux / d(unknown), times 1/dz^2; the flux enters the left cell with +, the right with -.
      const double d_theta = k * m, d_c = k * flux_mobility_slope(c_face) * dtheta;
      for (const auto& [row, sign] : {std::pair{left + kC, 1.0}, std::pair{right + kC, -1.0}}) {
        jac.add(row, right + kTheta, sign * d_theta);
        jac.add(row, left + kTheta, -sign * d_theta);
        jac.add(row, left + kC, sign * d_c);
        jac.add(row, right + kC, sign * d_c);
      }
    }
  }

  ConservedOperator conserved() const { return {2, grid(), p(kXi), p(kEta) / p(kXi)}; }

  ConservedTerms terms(const double* y) const {
    const int n = grid().cells;
    ConservedTerms t;
    t.g.resize(n);
    t.dg_du.resize(n);
    t.dg_dv.resize(n);
    for (int i = 0; i < n; ++i) {
      const double c = y[2 * i + kC], quench = y[2 * i + kTheta] - p(kThetaC);
      t.g[i] = -quench * c + c * c * c;
      t.dg_du[i] = -quench + 3 * c * c;
      t.dg_dv[i] = -c;
    }
    face_mobility(y, 2, n, p(kD0), false, 0.0, t);
    return t;
  }
};

}  // namespace

std::unique_ptr<Model> make_aranson_tsimring(const Grid& grid) {
  return std::make_unique<AransonTsimring>(grid);
}

}  // namespace drumseg::continuum
