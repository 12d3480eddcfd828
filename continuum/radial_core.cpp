// radial_core: the surface bands over a conserved radial core of small grains that carries grains
// between S-bands and exchanges them with the surface (docs/models.md; a reconstruction). The
// slice is a shell, a share 1 - f of its volume, with order parameter u (the bands), and a core, a
// share f, with order parameter w (core_small = phi_mid + phi_amp w). With the free energy
//   F = int (1 - f) [u^4/4 - u^2/2 + xi^2 u_z^2 / 2] + f [beta (w - w_r)^2 / 2 + beta l_c^2 w_z^2 / 2 - chi u w] dz
// and the chemical potentials per unit of each field's own grains, r = f / (1 - f),
//   mu_u = u^3 - u - xi^2 u_zz - r chi w,     mu_w = beta (w - w_r) - beta l_c^2 w_zz - chi u,
//   du/dt = d/dz [ D0 m(u) d/dz mu_u ] - E / (1 - f),
//   dw/dt = d/dz [ D_c n(w) d/dz mu_w ] + E / f,      E = Gamma (mu_u - mu_w),
//   m = 1 or (1 - u^2)_+ + floor (the shell is blocked by pure bands); the core conducts in
//   proportion to its excess, D_c n(w) = D_c (w)_+ + D0 floor (a lost core, w <= 0, as a pure band),
//   walls: no flux of either field, xi du/dn = eta, dw/dn = 0.
// (1 - f) u + f w, and so the integral of c_small, is conserved to round-off: the exchange moves
// grains between shell and core in equal amounts, and each transport telescopes. Under a pure
// L-band wider than a few l_c the core's equilibrium w = w_r + chi u / beta falls below 0: the core
// there returns its grains to the shell and stops conducting, so the S-bands on either side no
// longer exchange grains through it. No parameter is a time: a mixed shell keeps its core.
#include "continuum/conserved.hpp"
#include "continuum/registry.hpp"

#include <algorithm>
#include <cmath>

namespace drumseg::continuum {

namespace {

enum Index {
  kChi = kCommonParameters,
  kBeta,
  kRange,
  kExcess,
  kExchange,
  kCoreDiffusivity,
  kCoreFraction,
  kDegenerate,
  kFloor
};
constexpr int kU = 0, kW = 1;

std::vector<Parameter> parameters() {
  using R = Parameter::Rule;
  std::vector<Parameter> list = common_parameters();
  list.push_back({"chi", 1.0, R::non_negative, "1", "coupling of the core's composition to the shell's above it"});
  list.push_back({"beta", 2.0, R::positive, "1", "stiffness of the core composition"});
  list.push_back({"core_range", 3.0, R::positive, "m", "axial range l_c over which the core's composition is smoothed"});
  list.push_back({"core_excess", 0.3, R::any, "1", "w_r: the core's small-grain excess (in phi_amp) under a mixed shell"});
  list.push_back({"exchange_rate", 1.0, R::non_negative, "1/rotation", "rate Gamma of grain exchange between shell and core"});
  list.push_back({"core_diffusivity", 20.0, R::positive, "m^2/rotation", "axial mobility D_c of the core per unit excess w"});
  list.push_back({"core_fraction", 0.3, R::fraction, "1", "share f of the slice's volume in the core"});
  list.push_back({"degenerate_mobility", 1.0, R::flag, "", "shell mobility (1 - u^2)_+ + mobility_floor instead of 1"});
  list.push_back({"mobility_floor", 0.01, R::positive, "1", "mobility left in pure bands and in a lost core"});
  return list;
}

class RadialCore final : public Model {
public:
  explicit RadialCore(const Grid& grid) : Model(grid, parameters()) {}
  std::string_view name() const override { return "radial_core"; }
  int fields() const override { return 2; }
  int bandwidth() const override { return 4; }

  void rhs(double, const double* y, double* ydot) const override {
    const ConservedTerms tu = shell_terms(y), tw = core_terms(y);
    const ConservedOperator ou = shell(), ow = core();
    const std::vector<double> mu = ou.chemical_potential(y, tu), mw = ow.chemical_potential(y, tw);
    ou.rate(mu, tu, ydot);
    ow.rate(mw, tw, ydot);
    const double f = p(kCoreFraction);
    for (int i = 0; i < grid().cells; ++i) {
      const double e = p(kExchange) * (mu[i] - mw[i]);
      ydot[2 * i + kU] -= e / (1 - f);
      ydot[2 * i + kW] += e / f;
    }
  }

  void jacobian(double, const double* y, JacobianSink& jac) const override {
    const ConservedTerms tu = shell_terms(y), tw = core_terms(y);
    const ConservedOperator ou = shell(), ow = core();
    ou.jacobian(ou.chemical_potential(y, tu), tu, jac);
    ow.jacobian(ow.chemical_potential(y, tw), tw, jac);
    const double f = p(kCoreFraction), gu = p(kExchange) / (1 - f), gw = p(kExchange) / f;
    for (int i = 0; i < grid().cells; ++i) {
      ou.potential_jacobian(2 * i + kU, i, tu, -gu, jac);
      ow.potential_jacobian(2 * i + kU, i, tw, gu, jac);
      ou.potential_jacobian(2 * i + kW, i, tu, gw, jac);
      ow.potential_jacobian(2 * i + kW, i, tw, -gw, jac);
    }
  }

  // The core in exchange equilibrium with the shell above it, mu_w = mu_u without the gradients.
  void state_from_profile(std::span<const double> u, std::span<double> y) const override {
    const double chi = p(kChi), beta = p(kBeta), r = ratio();
    for (std::size_t i = 0; i < u.size(); ++i) {
      y[2 * i + kU] = u[i];
      y[2 * i + kW] = (u[i] * u[i] * u[i] - u[i] + chi * u[i] + beta * p(kExcess)) / (beta + r * chi);
    }
  }

  std::vector<OutputField> output_fields() const override {
    std::vector<OutputField> f = Model::output_fields();
    f.push_back({"core_small", "small-grain volume fraction of the radial core"});
    return f;
  }

  // c_small is the whole slice's, shell and core together (as the DEM counts it); core_small the core's.
  void output_field(int which, double, const double* y, double* out) const override {
    const double f = p(kCoreFraction);
    for (int i = 0; i < grid().cells; ++i) {
      const double u = y[2 * i + kU], w = y[2 * i + kW];
      out[i] = small_fraction(which == 0 ? (1 - f) * u + f * w : w);
    }
  }

private:
  double ratio() const { return p(kCoreFraction) / (1 - p(kCoreFraction)); }

  ConservedOperator shell() const { return {2, grid(), p(kXi), p(kEta) / p(kXi), kU, kW}; }
  ConservedOperator core() const { return {2, grid(), p(kRange) * std::sqrt(p(kBeta)), 0.0, kW, kU}; }

  ConservedTerms shell_terms(const double* y) const {
    const int n = grid().cells;
    ConservedTerms t;
    t.g.resize(n);
    t.dg_du.resize(n);
    t.dg_dv.assign(n, -ratio() * p(kChi));
    for (int i = 0; i < n; ++i) {
      const double u = y[2 * i + kU];
      t.g[i] = u * u * u - u - ratio() * p(kChi) * y[2 * i + kW];
      t.dg_du[i] = 3 * u * u - 1;
    }
    face_mobility(y, 2, n, p(kD0), p(kDegenerate) != 0, p(kFloor), t);
    return t;
  }

  ConservedTerms core_terms(const double* y) const {
    const int n = grid().cells;
    const double dc = p(kCoreDiffusivity);
    ConservedTerms t;
    t.g.resize(n);
    t.dg_du.assign(n, p(kBeta));
    t.dg_dv.assign(n, -p(kChi));
    for (int i = 0; i < n; ++i) t.g[i] = p(kBeta) * (y[2 * i + kW] - p(kExcess)) - p(kChi) * y[2 * i + kU];
    t.mobility.resize(n - 1);
    t.dmob_left.resize(n - 1);
    t.dmob_right.resize(n - 1);
    for (int i = 0; i < n - 1; ++i) {
      const double w = 0.5 * (y[2 * i + kW] + y[2 * (i + 1) + kW]);
      t.mobility[i] = dc * std::max(w, 0.0) + p(kD0) * p(kFloor);
      t.dmob_left[i] = t.dmob_right[i] = w > 0 ? 0.5 * dc : 0.0;
    }
    return t;
  }
};

}  // namespace

std::unique_ptr<Model> make_radial_core(const Grid& grid) { return std::make_unique<RadialCore>(grid); }

}  // namespace drumseg::continuum
