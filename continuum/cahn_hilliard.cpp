// cahn_hilliard: the base model, the negative-diffusion instability of Zik et al. / Savage
// regularised by a fourth-order term (docs/models.md; research/continuum_models.md sec. 4).
//   du/dt = d/dz [ D0 m(u) d/dz mu ],   mu = u^3 - u - xi^2 d^2u/dz^2,
//   m = 1, or the degenerate m = (1 - u^2)_+ + mobility_floor,
//   walls: no flux (d mu/dz = 0) and the wall affinity xi du/dn = eta (outward normal n).
// u = +1 is a small-grain band, u = -1 a large-grain band; c_small = phi_mid + phi_amp u.
// Linear growth of cos(k z) about u0: sigma = D0 m(u0) k^2 [(1 - 3 u0^2) - xi^2 k^2].
#include "continuum/conserved.hpp"
#include "continuum/registry.hpp"

namespace drumseg::continuum {

namespace {

enum Index { kDegenerate = kCommonParameters, kFloor };

std::vector<Parameter> parameters() {
  using R = Parameter::Rule;
  std::vector<Parameter> list = common_parameters();
  list.push_back({"degenerate_mobility", 0.0, R::flag, "", "m = (1 - u^2)_+ + mobility_floor instead of 1"});
  list.push_back({"mobility_floor", 0.01, R::positive, "1", "mobility left in pure bands (degenerate mobility)"});
  return list;
}

class CahnHilliard final : public Model {
public:
  explicit CahnHilliard(const Grid& grid) : Model(grid, parameters()) {}
  std::string_view name() const override { return "cahn_hilliard"; }
  int fields() const override { return 1; }
  int bandwidth() const override { return 2; }

  void rhs(double, const double* y, double* ydot) const override {
    const ConservedTerms t = terms(y);
    const ConservedOperator op = conserved();
    op.rate(op.chemical_potential(y, t), t, ydot);
  }

  void jacobian(double, const double* y, JacobianSink& jac) const override {
    const ConservedTerms t = terms(y);
    const ConservedOperator op = conserved();
    op.jacobian(op.chemical_potential(y, t), t, jac);
  }

  void state_from_profile(std::span<const double> u, std::span<double> y) const override {
    std::copy(u.begin(), u.end(), y.begin());
  }

private:
  ConservedOperator conserved() const { return {1, grid(), p(kXi), p(kEta) / p(kXi)}; }

  ConservedTerms terms(const double* y) const {
    const int n = grid().cells;
    ConservedTerms t;
    t.g.resize(n);
    t.dg_du.resize(n);
    for (int i = 0; i < n; ++i) {
      t.g[i] = y[i] * y[i] * y[i] - y[i];
      t.dg_du[i] = 3 * y[i] * y[i] - 1;
    }
    face_mobility(y, 1, n, p(kD0), p(kDegenerate) != 0, p(kFloor), t);
    return t;
  }
};

}  // namespace

std::unique_ptr<Model> make_cahn_hilliard(const Grid& grid) { return std::make_unique<CahnHilliard>(grid); }

}  // namespace drumseg::continuum
