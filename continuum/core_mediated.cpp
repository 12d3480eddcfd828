// core_mediated: the radial core of small grains as a field w that mediates a longer-range
// interaction between bands and erodes (model C of research/continuum_models.md sec. 5.4; a
// reconstruction, docs/models.md). With the core presence a(t),
//   du/dt = d/dz [ D0 m(u) d/dz mu ],   mu = u^3 - u - xi^2 d^2u/dz^2 - chi a w,
//   dw/dt = -Gamma [ beta w - beta l_c^2 d^2w/dz^2 - chi a u ],
//   a(t)  = 1 - (t/core_lifetime)^2 for t < core_lifetime, then 0: the core erodes slowly, then
//           breaks up at core_lifetime (the paper's "coarsening stops when the radial core breaks"),
//   walls: no flux of u, the wall affinity xi du/dn = eta, dw/dn = 0.
// The screened field w carries band interactions over l_c instead of the interface length xi,
// so bands keep merging while the core lives; once a = 0 the model is Cahn-Hilliard and
// coarsening arrests. Linear modes cos(k z) about u0 (m0 = m(u0), a fixed) evolve with
//   A(k) = [ -D0 m0 k^2 (3 u0^2 - 1 + xi^2 k^2)   D0 m0 k^2 chi a ;  Gamma chi a   -Gamma beta (1 + l_c^2 k^2) ].
// /fields/core_small = a(t) (phi_mid + phi_amp clamp(beta w / (chi a), -1, 1)): the core's
// presence times the composition its field carries (w = chi a u / beta in equilibrium).
#include "continuum/conserved.hpp"
#include "continuum/registry.hpp"

#include <algorithm>

namespace drumseg::continuum {

namespace {

enum Index { kChi = kCommonParameters, kBeta, kRange, kExchange, kLifetime, kDegenerate, kFloor };
constexpr int kU = 0, kW = 1;

std::vector<Parameter> parameters() {
  using R = Parameter::Rule;
  std::vector<Parameter> list = common_parameters();
  list.push_back({"chi", 0.5, R::non_negative, "1", "coupling of the bands to the core"});
  list.push_back({"beta", 1.0, R::positive, "1", "stiffness of the core field"});
  list.push_back({"core_range", 5.0, R::positive, "m", "range l_c of the core-mediated interaction (~ drum radius)"});
  list.push_back({"exchange_rate", 1.0, R::positive, "1/rotation", "rate Gamma at which the core follows the bands"});
  list.push_back({"core_lifetime", 1000.0, R::positive, "rotation", "time at which the core has eroded away"});
  list.push_back({"degenerate_mobility", 0.0, R::flag, "", "m = (1 - u^2)_+ + mobility_floor instead of 1"});
  list.push_back({"mobility_floor", 0.01, R::positive, "1", "mobility left in pure bands (degenerate mobility)"});
  return list;
}

class CoreMediated final : public Model {
public:
  explicit CoreMediated(const Grid& grid) : Model(grid, parameters()) {}
  std::string_view name() const override { return "core_mediated"; }
  int fields() const override { return 2; }
  int bandwidth() const override { return 4; }

  void rhs(double t, const double* y, double* ydot) const override {
    const double a = presence(t);
    const ConservedTerms terms = conserved_terms(y, a);
    const ConservedOperator op = conserved();
    op.rate(op.chemical_potential(y, terms), terms, ydot);
    const int n = grid().cells;
    const double range2 = p(kRange) * p(kRange);
    for (int i = 0; i < n; ++i)
      ydot[2 * i + kW] = -p(kExchange) * (p(kBeta) * y[2 * i + kW] - p(kChi) * a * y[2 * i + kU]) +
                         neumann_diffusion(y, 2, kW, n, grid().dz(), i, p(kExchange) * p(kBeta) * range2);
  }

  void jacobian(double t, const double* y, JacobianSink& jac) const override {
    const double a = presence(t);
    const ConservedTerms terms = conserved_terms(y, a);
    const ConservedOperator op = conserved();
    op.jacobian(op.chemical_potential(y, terms), terms, jac);
    const int n = grid().cells;
    neumann_diffusion_jacobian(2, kW, n, grid().dz(), p(kExchange) * p(kBeta) * p(kRange) * p(kRange), jac);
    for (int i = 0; i < n; ++i) {
      jac.add(2 * i + kW, 2 * i + kW, -p(kExchange) * p(kBeta));
      jac.add(2 * i + kW, 2 * i + kU, p(kExchange) * p(kChi) * a);
    }
  }

  void state_from_profile(std::span<const double> u, std::span<double> y) const override {
    for (std::size_t i = 0; i < u.size(); ++i) {
      y[2 * i + kU] = u[i];
      y[2 * i + kW] = p(kChi) * presence(0) * u[i] / p(kBeta);
    }
  }

  std::vector<OutputField> output_fields() const override {
    std::vector<OutputField> f = Model::output_fields();
    f.push_back({"core_small", "small-grain volume fraction of the radial core, times the core presence"});
    return f;
  }

  void output_field(int which, double t, const double* y, double* out) const override {
    if (which == 0) return Model::output_field(which, t, y, out);
    const double a = presence(t), scale = p(kChi) * a;
    for (int i = 0; i < grid().cells; ++i)
      out[i] = scale > 0 ? a * small_fraction(std::clamp(p(kBeta) * y[2 * i + kW] / scale, -1.0, 1.0)) : 0.0;
  }

private:
  double presence(double t) const {
    const double age = t / p(kLifetime);
    return age < 1 ? 1 - age * age : 0.0;
  }

  ConservedOperator conserved() const { return {2, grid(), p(kXi), p(kEta) / p(kXi)}; }

  ConservedTerms conserved_terms(const double* y, double a) const {
    const int n = grid().cells;
    ConservedTerms t;
    t.g.resize(n);
    t.dg_du.resize(n);
    t.dg_dv.assign(n, -p(kChi) * a);
    for (int i = 0; i < n; ++i) {
      const double u = y[2 * i + kU];
      t.g[i] = u * u * u - u - p(kChi) * a * y[2 * i + kW];
      t.dg_du[i] = 3 * u * u - 1;
    }
    face_mobility(y, 2, n, p(kD0), p(kDegenerate) != 0, p(kFloor), t);
    return t;
  }
};

}  // namespace

std::unique_ptr<Model> make_core_mediated(const Grid& grid) { return std::make_unique<CoreMediated>(grid); }

}  // namespace drumseg::continuum
