#include "continuum/integrate.hpp"

#include "continuum/steppers.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace drumseg::continuum {

namespace {

// RK4's stability region reaches -2.785 on the negative real axis (|R(z)| = 1 for
// R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24) and +-2.828 i on the imaginary axis; the spectrum of the
// segregation operators is real or nearly so, and the smaller reach is used to be safe.
constexpr double kRk4Reach = 2.785;

class DenseRowSums final : public JacobianSink {
public:
  explicit DenseRowSums(int n) : sums_(n, 0.0), entries_() {}
  void add(int row, int col, double value) override { entries_[{row, col}] += value; }
  double max_row_sum() {
    for (const auto& [rc, v] : entries_) sums_[rc.first] += std::abs(v);
    return *std::max_element(sums_.begin(), sums_.end());
  }

private:
  std::vector<double> sums_;
  std::map<std::pair<int, int>, double> entries_;
};

void check_explicit_step(const Model& model, double t0, const std::vector<double>& y0, SolverSettings& s,
                         Statistics& st) {
  st.explicit_dt_limit = explicit_step_limit(model, t0, y0);
  if (s.dt == 0) s.dt = kDefaultStabilityFraction * st.explicit_dt_limit;
  if (s.dt > st.explicit_dt_limit && !s.allow_unstable) {
    std::ostringstream what;
    what << "solver.dt = " << s.dt << " rotations is above the explicit RK4 stability limit "
         << st.explicit_dt_limit << " (set solver.allow_unstable = true to try anyway)";
    throw SolveError(what.str(), exit_refused);
  }
}

}  // namespace

const char* method_name(Method m) {
  switch (m) {
    case Method::cvode: return "cvode";
    case Method::arkode: return "arkode";
    case Method::explicit_rk4: return "explicit";
  }
  return "?";
}

double explicit_stability_limit(const Model& model, double t, const std::vector<double>& y) {
  DenseRowSums sums(model.size());
  model.jacobian(t, y.data(), sums);
  // Gershgorin: every eigenvalue lies within the largest absolute row sum of the Jacobian.
  return kRk4Reach / sums.max_row_sum();
}

double explicit_step_limit(const Model& model, double t0, const std::vector<double>& y0) {
  double limit = explicit_stability_limit(model, t0, y0);
  std::vector<double> y(model.size());
  for (double u : {kPlateauProbe, -kPlateauProbe}) {
    model.state_from_profile(std::vector<double>(model.grid().cells, u), y);
    limit = std::min(limit, explicit_stability_limit(model, t0, y));
  }
  return limit;
}

Statistics integrate(Model& model, std::vector<double> y0, double t0, const std::vector<double>& output_times,
                     const SolverSettings& settings, const FrameSink& frame) {
  SolverSettings s = settings;
  switch (s.method) {
    case Method::cvode: return detail::run_cvode(model, y0, t0, output_times, s, frame, {}, {}, {});
    case Method::arkode: return detail::run_arkode(model, y0, t0, output_times, s, frame);
    case Method::explicit_rk4: {
      Statistics limit;
      check_explicit_step(model, t0, y0, s, limit);
      Statistics st = detail::run_explicit(model, std::move(y0), t0, output_times, s, frame);
      st.explicit_dt_limit = limit.explicit_dt_limit;
      return st;
    }
  }
  throw SolveError("unknown integration method", exit_refused);
}

Trajectory solve(Model& model, const std::vector<double>& y0, double t0, const std::vector<double>& output_times,
                 const SolverSettings& settings, const std::vector<std::string>& sensitivity_parameters,
                 const std::vector<std::vector<double>>& initial_sensitivities) {
  Trajectory out;
  auto frame = [&](double t, const std::vector<double>& y) {
    out.times.push_back(t);
    out.y.push_back(y);
  };
  if (sensitivity_parameters.empty()) {
    out.statistics = integrate(model, y0, t0, output_times, settings, frame);
    return out;
  }
  if (settings.method != Method::cvode)
    throw SolveError("sensitivities need solver.method = \"cvode\" (CVODES)", exit_refused);
  std::vector<int> indices;
  for (const std::string& name : sensitivity_parameters) {
    const int i = model.parameter_index(name);
    if (i < 0 || model.parameter_list()[i].rule == Parameter::Rule::flag)
      throw SolveError(name + ": not a numeric parameter of " + std::string(model.name()), exit_refused);
    indices.push_back(i);
  }
  out.parameters = sensitivity_parameters;
  out.dy_dp.resize(indices.size());
  auto sens = [&](double, const std::vector<std::vector<double>>& s) {
    for (std::size_t k = 0; k < s.size(); ++k) out.dy_dp[k].push_back(s[k]);
  };
  if (!initial_sensitivities.empty() && initial_sensitivities.size() != indices.size())
    throw SolveError("one initial sensitivity per sensitivity parameter", exit_refused);
  out.statistics = detail::run_cvode(model, y0, t0, output_times, settings, frame, indices, sens, initial_sensitivities);
  return out;
}

}  // namespace drumseg::continuum
