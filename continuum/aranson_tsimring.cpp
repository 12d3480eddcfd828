// aranson_tsimring: the concentration c coupled to the dynamic angle of repose theta (after
// Aranson & Tsimring, PRL 82, 4643 (1999); the equations are a reconstruction, docs/models.md).
//   dc/dt     = D0 d^2/dz^2 [ -(theta - theta_c) c + c^3 - xi^2 d^2c/dz^2 ],
//   dtheta/dt = nu d^2theta/dz^2 - gamma (theta - theta0 - alpha c),
//   walls: no flux of c, the wall affinity xi dc/dn = eta, dtheta/dn = 0.
// theta is the angle in units of angle_unit radians. Linear modes cos(k z) about c0 and
// theta_bar = theta0 + alpha c0 evolve with
//   A(k) = [ D0 k^2 (tau - 3 c0^2 - xi^2 k^2)   D0 c0 k^2 ;  gamma alpha   -(gamma + nu k^2) ],
// tau = theta_bar - theta_c: stationary bands when det A < 0, oscillating bands (Hopf) when the
// eigenvalues are complex with a positive real part, which needs alpha c0 < 0 and slow gamma.
#include "continuum/conserved.hpp"
#include "continuum/registry.hpp"

namespace drumseg::continuum {

namespace {

enum Index { kThetaC = kCommonParameters, kTheta0, kAlpha, kGamma, kNu, kAngleUnit };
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
    for (int i = 0; i < n; ++i)
      ydot[2 * i + kTheta] = neumann_diffusion(y, 2, kTheta, n, grid().dz(), i, p(kNu)) -
                             p(kGamma) * (y[2 * i + kTheta] - p(kTheta0) - p(kAlpha) * y[2 * i + kC]);
  }

  void jacobian(double, const double* y, JacobianSink& jac) const override {
    const ConservedTerms t = terms(y);
    const ConservedOperator op = conserved();
    op.jacobian(op.chemical_potential(y, t), t, jac);
    const int n = grid().cells;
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
