#include "coupling/fit.hpp"

#include "continuum/registry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace drumseg::coupling {

namespace {

using continuum::Model;
using continuum::Parameter;

std::string rotations_text(const Observations& obs) {
  std::ostringstream o;
  o << "(the run covers rotations " << obs.rotations.front() << " to " << obs.rotations.back() << ")";
  return o.str();
}

// The parameters each model fits (docs/coupling.md, Fit); the rest are held at their start values.
std::vector<FittedParameter> fitted_parameters(const Model& m, const Observations& obs) {
  std::vector<std::string> names{"D0", "xi", "eta"};
  if (m.name() == "aranson_tsimring") {
    names.insert(names.end(), {"theta_c", "alpha", "gamma"});
    // theta0 is set apart from theta_c only by the measured angle itself.
    if (obs.angle) names.push_back("theta0");
  } else if (m.name() == "core_mediated") {
    names.insert(names.end(), {"chi", "core_range", "exchange_rate"});
    if (obs.core) names.push_back("core_lifetime");
  }
  std::vector<FittedParameter> out;
  for (const std::string& n : names) {
    const Parameter& q = m.parameter_list().at(m.parameter_index(n));
    using S = FittedParameter::Scale;
    // core_mediated reads chi only through chi^2 (w scales with chi): the cost is flat in chi and in
    // log chi at chi = 0, which holds the minimisation in the uncoupled model. Its core's lag ~1 /
    // exchange_rate vanishes smoothly in the fast limit, where the cost is flat in log rate.
    const bool positive = q.rule == Parameter::Rule::positive || q.rule == Parameter::Rule::non_negative;
    out.push_back({n, n == "chi" ? S::square : n == "exchange_rate" ? S::reciprocal : positive ? S::log : S::linear});
  }
  return out;
}

// Start values on the run's scales: an interface of 1.5 slices, one e-fold of the fastest
// Cahn-Hilliard mode (D0 / (4 xi^2)) over the window, rates of 10 per window.
void default_start(Model& m, const Observations& obs, const Window& w) {
  const double span = std::max(w.to - obs.rotations[w.first], 1e-12);
  const double xi = 1.5 * obs.length / obs.cells;
  m.set_parameter("D0", 4 * xi * xi / span);
  m.set_parameter("xi", xi);
  m.set_parameter("eta", 0.0);
  m.set_parameter("phi_mid", obs.phi_mid);
  m.set_parameter("phi_amp", obs.phi_amp);
  if (m.name() == "aranson_tsimring") {
    double theta0 = 1;
    if (obs.angle) {
      double sum = 0;
      long n = 0;
      for (int f : w.frames)
        for (int i = 0; i < obs.cells; ++i) {
          const double v = obs.angle->values[static_cast<std::size_t>(f) * obs.cells + i];
          if (!std::isnan(v)) sum += v, ++n;
        }
      if (n > 0) theta0 = sum / n / obs.angle_unit;
    }
    m.set_parameter("angle_unit", obs.angle_unit);
    m.set_parameter("theta0", theta0);
    m.set_parameter("theta_c", theta0 - 1);
    m.set_parameter("alpha", 0.0);
    m.set_parameter("gamma", 10 / span);
  } else if (m.name() == "core_mediated") {
    m.set_parameter("core_range", obs.length / 8);
    m.set_parameter("exchange_rate", 10 / span);
    m.set_parameter("core_lifetime", 10 * std::max(w.holdout_to, span));
  }
}

}  // namespace

double FittedParameter::to_x(double p) const {
  switch (scale) {
    case Scale::log: return std::log(p);
    case Scale::square: return p * p;
    case Scale::reciprocal: return 1 / p;
    case Scale::linear: break;
  }
  return p;
}

double FittedParameter::from_x(double x) const {
  if ((scale == Scale::square || scale == Scale::reciprocal) && !(x > 0))
    throw std::domain_error(name + " fitted in a variable <= 0");
  switch (scale) {
    case Scale::log: return std::exp(x);
    case Scale::square: return std::sqrt(x);
    case Scale::reciprocal: return 1 / x;
    case Scale::linear: break;
  }
  return x;
}

double FittedParameter::dp_dx(double p) const {
  switch (scale) {
    case Scale::log: return p;
    case Scale::square: return 0.5 / p;
    case Scale::reciprocal: return -p * p;
    case Scale::linear: break;
  }
  return 1;
}

double FittedParameter::lower_x() const {
  // A squared coupling of 1e-8 acts like none and keeps dp/dx = 1 / (2 p) finite; at a rate of 1000
  // per rotation the core follows within 1e-3 rotation, instantly at any frame spacing.
  if (scale == Scale::square) return 1e-8;
  if (scale == Scale::reciprocal) return 1e-3;
  return -std::numeric_limits<double>::infinity();
}

namespace {

int output_index(const Model& m, const std::string& name) {
  const auto f = m.output_fields();
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f[i].name == name) return static_cast<int>(i);
  throw std::logic_error(name + ": not an output of " + std::string(m.name()));
}

}  // namespace

Window resolve_window(const Observations& obs, const FitOptions& opt) {
  const double first = obs.rotations.front(), last = obs.rotations.back();
  const auto inside = [&](const char* flag, double v) {
    if (v < first - 1e-9 || v > last + 1e-9) {
      std::ostringstream o;
      o << flag << " " << v << " is outside the run " << rotations_text(obs);
      throw std::invalid_argument(o.str());
    }
  };
  Window w;
  w.from = opt.from.value_or(obs.settled_rotations);
  inside("--from", w.from);
  w.holdout_to = opt.holdout_to.value_or(last);
  inside("--holdout-to", w.holdout_to);
  w.to = opt.to.value_or(w.from + 2.0 / 3.0 * (w.holdout_to - w.from));
  inside("--to", w.to);
  if (!(w.to > w.from)) throw std::invalid_argument("--to must be after --from");
  if (w.holdout_to < w.to) throw std::invalid_argument("--holdout-to must not be before --to");
  w.first = -1;
  for (int f = 0; f < obs.frames(); ++f) {
    const double t = obs.rotations[f];
    if (w.first < 0 && t >= w.from - 1e-9) w.first = f;
    else if (w.first >= 0 && t <= w.to + 1e-9) w.frames.push_back(f);
    else if (w.first >= 0 && t <= w.holdout_to + 1e-9) w.holdout.push_back(f);
  }
  if (w.frames.size() < 2) {
    std::ostringstream o;
    o << "the window --from " << w.from << " --to " << w.to << " holds fewer than 3 frames " << rotations_text(obs);
    throw std::invalid_argument(o.str());
  }
  return w;
}

FitProblem::FitProblem(const Observations& obs, const FitOptions& options)
    : obs_(obs), options_(options), window_(resolve_window(obs, options)) {
  model_ = continuum::make_model(options.model, continuum::Grid{obs.cells, obs.length});
  default_start(*model_, obs, window_);
  for (const auto& [name, value] : options.start) {
    if (model_->parameter_index(name) < 0)
      throw std::invalid_argument("--start " + name + ": not a parameter of " + options.model);
    model_->set_parameter(name, value);
  }
  fitted_ = fitted_parameters(*model_, obs);
  for (const FittedParameter& p : fitted_) {
    const double v = model_->parameter_values()[model_->parameter_index(p.name)];
    if (p.scale != FittedParameter::Scale::linear && !(v > 0))
      throw std::invalid_argument("--start " + p.name + " must be > 0 (it is fitted as " +
                                  (p.scale == FittedParameter::Scale::log ? "log" : p.scale == FittedParameter::Scale::square ? "its square" : "its reciprocal") + ")");
    start_values_.push_back(v);
  }
  field_names_ = {"c_small"};
  observed_ = {&obs.small};
  if (model_->name() == "aranson_tsimring" && obs.angle) field_names_.push_back("angle"), observed_.push_back(&*obs.angle);
  if (model_->name() == "core_mediated" && obs.core) field_names_.push_back("core_small"), observed_.push_back(&*obs.core);
  for (const ObservedField* f : observed_)
    if (!(f->noise > 0)) throw std::invalid_argument("the " + f->name + " field has no measurable noise (constant in time)");
  const auto c = start_profile(obs, obs.small.values, t0(), options.start_half_width);
  profile_.resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) profile_[i] = std::isnan(c[i]) ? 0.0 : (c[i] - obs.phi_mid) / obs.phi_amp;
  y0_.resize(model_->size());
  model_->state_from_profile(profile_, y0_);
}

FitProblem::~FitProblem() = default;

double FitProblem::t0() const { return obs_.rotations[window_.first]; }

std::vector<double> FitProblem::start_x() const {
  std::vector<double> x;
  for (std::size_t k = 0; k < fitted_.size(); ++k) x.push_back(fitted_[k].to_x(start_values_[k]));
  x.insert(x.end(), profile_.begin(), profile_.end());
  return x;
}

std::vector<double> FitProblem::lower_bounds() const {
  std::vector<double> lower(fitted_.size() + profile_.size(), -std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < fitted_.size(); ++k) lower[k] = fitted_[k].lower_x();
  return lower;
}

std::vector<double> FitProblem::to_parameters(const std::vector<double>& x) const {
  std::vector<double> p(fitted_.size());
  for (std::size_t k = 0; k < p.size(); ++k) p[k] = fitted_[k].from_x(x[k]);
  return p;
}

void FitProblem::set(const std::vector<double>& x) {
  const auto p = to_parameters(x);
  for (std::size_t k = 0; k < p.size(); ++k) model_->set_parameter(fitted_[k].name, p[k]);
  profile_.assign(x.begin() + static_cast<std::ptrdiff_t>(p.size()), x.end());
  model_->state_from_profile(profile_, y0_);
}

continuum::Trajectory FitProblem::trajectory(const std::vector<double>& x, bool through_holdout) {
  set(x);
  std::vector<double> times;
  for (int f : window_.frames) times.push_back(obs_.rotations[f]);
  if (through_holdout)
    for (int f : window_.holdout) times.push_back(obs_.rotations[f]);
  return continuum::solve(*model_, y0_, t0(), times, options_.solver);
}

std::vector<double> FitProblem::residuals(const continuum::Trajectory& tr) const {
  std::vector<double> r, out(obs_.cells);
  for (std::size_t k = 0; k < observed_.size(); ++k) {
    const int which = output_index(*model_, field_names_[k]);
    for (std::size_t j = 0; j < window_.frames.size(); ++j) {
      model_->output_field(which, tr.times[j + 1], tr.y[j + 1].data(), out.data());
      const double* o = observed_[k]->values.data() + static_cast<std::size_t>(window_.frames[j]) * obs_.cells;
      for (int i = 0; i < obs_.cells; ++i)
        if (!std::isnan(o[i])) r.push_back((out[i] - o[i]) / observed_[k]->noise);
    }
  }
  return r;
}

LeastSquaresEvaluation FitProblem::evaluate(const std::vector<double>& x, bool with_jacobian, JacobianMethod method) {
  LeastSquaresEvaluation e;
  e.residual = residuals(trajectory(x, false));
  if (!with_jacobian) return e;
  const std::size_t np = fitted_.size(), nx = x.size();
  e.jacobian.resize(nx);
  if (method == JacobianMethod::differences) {
    // Central quotients in x: steps h (relative in p for log parameters, absolute in u for the
    // start profile): truncation ~h^2 against solver noise ~rtol / h.
    for (std::size_t k = 0; k < nx; ++k) {
      const bool relative = k < np && fitted_[k].scale != FittedParameter::Scale::log;
      double h = options_.difference_step * (relative ? std::max(1.0, std::abs(x[k])) : 1.0);
      if (k < np) h = std::min(h, 0.5 * (x[k] - fitted_[k].lower_x()));  // both points inside the bound
      std::vector<double> up = x, down = x;
      up[k] += h;
      down[k] -= h;
      const auto ru = residuals(trajectory(up, false)), rd = residuals(trajectory(down, false));
      e.jacobian[k].resize(ru.size());
      for (std::size_t i = 0; i < ru.size(); ++i) e.jacobian[k][i] = (ru[i] - rd[i]) / (2 * h);
    }
    set(x);
    return e;
  }
  set(x);
  const auto p = to_parameters(x);
  // CVODES differentiates with respect to entries of the model's parameter array. A start-profile
  // value u_i is a "parameter" that the right-hand side does not read (phi_mid, which only maps u
  // to c_small) with dy0/du_i as its initial sensitivity: its sensitivity is then dy/du_i.
  std::vector<std::string> names;
  for (const FittedParameter& q : fitted_) names.push_back(q.name);
  names.resize(nx, "phi_mid");
  // dy0/dx: central differences of the algebraic map from (parameters, profile) to the state.
  std::vector<std::vector<double>> dy0(nx, std::vector<double>(y0_.size()));
  std::vector<double> ya(y0_.size()), yb(y0_.size());
  for (std::size_t k = 0; k < nx; ++k) {
    if (k < np) {
      const double d = 1e-6 * std::max(std::abs(p[k]), 1e-3);
      model_->set_parameter(names[k], p[k] + d);
      model_->state_from_profile(profile_, ya);
      model_->set_parameter(names[k], p[k] - d);
      model_->state_from_profile(profile_, yb);
      model_->set_parameter(names[k], p[k]);
      for (std::size_t i = 0; i < ya.size(); ++i) dy0[k][i] = (ya[i] - yb[i]) / (2 * d);
    } else {
      std::vector<double> u = profile_;
      const std::size_t cell = k - np;
      u[cell] = profile_[cell] + 1e-6;
      model_->state_from_profile(u, ya);
      u[cell] = profile_[cell] - 1e-6;
      model_->state_from_profile(u, yb);
      for (std::size_t i = 0; i < ya.size(); ++i) dy0[k][i] = (ya[i] - yb[i]) / 2e-6;
    }
  }
  model_->state_from_profile(profile_, y0_);
  std::vector<double> times;
  for (int f : window_.frames) times.push_back(obs_.rotations[f]);
  continuum::Trajectory tr;
  try {
    tr = continuum::solve(*model_, y0_, t0(), times, options_.solver, names, dy0);
  } catch (const continuum::SolveError& error) {
    fallback_reason_ = error.what();
    // The sensitivities enter CVODES' error test and can fail it at parameters where the state
    // alone integrates (extreme values far from the data); difference quotients still work there.
    ++sensitivity_fallbacks_;
    return evaluate(x, true, JacobianMethod::differences);
  }
  // d output / dx = (d output / dy) dy/dx + the output map's explicit dependence on a parameter,
  // both by central quotients of the output map alone (exact to round-off for the linear maps of
  // c and angle).
  std::vector<double> plus(obs_.cells), minus(obs_.cells), shifted(model_->size()), dout(obs_.cells);
  for (std::size_t k = 0; k < nx; ++k) {
    auto& col = e.jacobian[k];
    col.reserve(e.residual.size());
    const double chain = k < np ? fitted_[k].dp_dx(p[k]) : 1.0;
    for (std::size_t f = 0; f < observed_.size(); ++f) {
      const int which = output_index(*model_, field_names_[f]);
      for (std::size_t j = 0; j < window_.frames.size(); ++j) {
        const double t = tr.times[j + 1];
        const auto& y = tr.y[j + 1];
        const auto& s = tr.dy_dp[k][j + 1];
        double ymax = 1, smax = 0;
        for (std::size_t i = 0; i < y.size(); ++i) ymax = std::max(ymax, std::abs(y[i])), smax = std::max(smax, std::abs(s[i]));
        std::fill(dout.begin(), dout.end(), 0.0);
        if (smax > 0) {
          const double h = 1e-6 * ymax / smax;
          for (std::size_t i = 0; i < y.size(); ++i) shifted[i] = y[i] + h * s[i];
          model_->output_field(which, t, shifted.data(), plus.data());
          for (std::size_t i = 0; i < y.size(); ++i) shifted[i] = y[i] - h * s[i];
          model_->output_field(which, t, shifted.data(), minus.data());
          for (int i = 0; i < obs_.cells; ++i) dout[i] = (plus[i] - minus[i]) / (2 * h);
        }
        if (k < np) {
          const double d = 1e-6 * std::max(std::abs(p[k]), 1e-3);
          model_->set_parameter(names[k], p[k] + d);
          model_->output_field(which, t, y.data(), plus.data());
          model_->set_parameter(names[k], p[k] - d);
          model_->output_field(which, t, y.data(), minus.data());
          model_->set_parameter(names[k], p[k]);
          for (int i = 0; i < obs_.cells; ++i) dout[i] += (plus[i] - minus[i]) / (2 * d);
        }
        const double* o = observed_[f]->values.data() + static_cast<std::size_t>(window_.frames[j]) * obs_.cells;
        for (int i = 0; i < obs_.cells; ++i)
          if (!std::isnan(o[i])) col.push_back(dout[i] * chain / observed_[f]->noise);
      }
    }
  }
  return e;
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream o;
  o.precision(10);
  o << v;
  return o.str();
}

FitRecord fit(const Observations& obs, const FitOptions& options) {
  FitProblem problem(obs, options);
  const LeastSquaresProblem lsq = [&](const std::vector<double>& x, bool j) {
    return problem.evaluate(x, j, options.jacobian);
  };
  LevenbergOptions levenberg = options.levenberg;
  levenberg.lower = problem.lower_bounds();
  const LevenbergResult lm = levenberg_marquardt(lsq, problem.start_x(), levenberg);
  const Window& w = problem.window();
  // k model parameters, and the start profile's cells as nuisance parameters.
  const std::size_t k = problem.fitted().size(), nx = lm.x.size(), n = lm.at_x.residual.size();

  FitRecord rec;
  rec.model = options.model;
  rec.cells = obs.cells;
  rec.length = obs.length;
  for (const FittedParameter& q : problem.fitted()) rec.fitted.push_back(q.name);
  rec.values = problem.to_parameters(lm.x);
  // Covariance s^2 (J^T J)^-1 in x; se(p) = |dp/dx| se(x) (first order: p se(log p) for log
  // parameters), and the correlations are those of x.
  const double s2 = n > nx ? lm.cost / static_cast<double>(n - nx) : std::nan("");
  rec.stderrs.assign(k, std::nan(""));
  rec.correlation.assign(k * k, std::nan(""));
  try {
    const auto inv = normal_inverse(lm.at_x.jacobian);
    for (std::size_t a = 0; a < k; ++a) {
      rec.stderrs[a] = std::sqrt(s2 * inv[a * nx + a]) * std::abs(problem.fitted()[a].dp_dx(rec.values[a]));
      for (std::size_t b = 0; b < k; ++b)
        rec.correlation[a * k + b] = inv[a * nx + b] / std::sqrt(inv[a * nx + a] * inv[b * nx + b]);
    }
  } catch (const std::runtime_error&) {
    // A parameter the data do not determine: its standard error stays NaN (null in JSON).
  }
  const continuum::Trajectory tr = problem.trajectory(lm.x, true);
  Model& m = problem.model();
  for (std::size_t i = 0; i < m.parameter_list().size(); ++i)
    rec.parameters.emplace_back(m.parameter_list()[i].name, m.parameter_values()[i]);
  rec.from_rotations = obs.rotations[w.first];
  rec.to_rotations = obs.rotations[w.frames.back()];
  rec.holdout_from_rotations = w.holdout.empty() ? rec.to_rotations : obs.rotations[w.holdout.front()];
  rec.holdout_to_rotations = w.holdout.empty() ? rec.to_rotations : obs.rotations[w.holdout.back()];
  rec.observations = static_cast<long>(n);
  // Information criteria of Gaussian residuals with the fields' noise levels as relative weights
  // and one common scale estimated: AIC = n ln(RSS_w / n) + 2k, BIC = n ln(RSS_w / n) + k ln n,
  // k counting the start profile too (the same for every model on the same data).
  rec.aic = n * std::log(lm.cost / n) + 2.0 * nx;
  rec.bic = n * std::log(lm.cost / n) + nx * std::log(static_cast<double>(n));
  rec.converged = lm.converged;
  rec.iterations = lm.iterations;
  std::vector<double> c(obs.cells);
  double sum2 = 0, hold2 = 0;
  long count = 0, hold_count = 0;
  const auto compare = [&](int frame, std::size_t traj, bool fitted_frame) {
    m.output_field(0, tr.times[traj], tr.y[traj].data(), c.data());
    for (int i = 0; i < obs.cells; ++i) {
      const double o = obs.small.values[static_cast<std::size_t>(frame) * obs.cells + i];
      const double r = o - c[i];
      if (fitted_frame) {
        rec.observed.push_back(o);
        rec.fitted_field.push_back(c[i]);
        rec.residual.push_back(r);
      }
      if (std::isnan(r)) continue;
      (fitted_frame ? sum2 : hold2) += r * r;
      ++(fitted_frame ? count : hold_count);
    }
  };
  for (std::size_t j = 0; j < w.frames.size(); ++j) {
    rec.rotations.push_back(obs.rotations[w.frames[j]]);
    compare(w.frames[j], j + 1, true);
  }
  for (std::size_t j = 0; j < w.holdout.size(); ++j) compare(w.holdout[j], w.frames.size() + j + 1, false);
  rec.misfit = std::sqrt(sum2 / std::max(count, 1L));
  rec.holdout_error = hold_count > 0 ? std::sqrt(hold2 / hold_count) : std::nan("");
  rec.end_state = tr.y.back();
  rec.end_state_rotations = tr.times.back();
  return rec;
}

std::string fit_json(const FitRecord& fit, const Observations& obs) {
  std::ostringstream o;
  o << "{\"model\": \"" << fit.model << "\", \"parameters\": {";
  for (std::size_t i = 0; i < fit.fitted.size(); ++i)
    o << (i ? ", " : "") << "\"" << fit.fitted[i] << "\": {\"value\": " << json_number(fit.values[i])
      << ", \"stderr\": " << json_number(fit.stderrs[i]) << "}";
  o << "}, \"held\": {";
  bool first = true;
  for (const auto& [name, value] : fit.parameters) {
    if (std::find(fit.fitted.begin(), fit.fitted.end(), name) != fit.fitted.end()) continue;
    o << (first ? "" : ", ") << "\"" << name << "\": " << json_number(value);
    first = false;
  }
  o << "}, \"correlation\": [";
  const std::size_t k = fit.fitted.size();
  for (std::size_t a = 0; a < k; ++a) {
    o << (a ? ", " : "") << "[";
    for (std::size_t b = 0; b < k; ++b) o << (b ? ", " : "") << json_number(fit.correlation[a * k + b]);
    o << "]";
  }
  o << "], \"misfit\": " << json_number(fit.misfit) << ", \"noise\": " << json_number(obs.small.noise)
    << ", \"aic\": " << json_number(fit.aic) << ", \"bic\": " << json_number(fit.bic)
    << ", \"holdout_error\": " << json_number(fit.holdout_error) << ", \"converged\": " << (fit.converged ? "true" : "false")
    << ", \"iterations\": " << fit.iterations << ", \"observations\": " << fit.observations
    << ", \"window\": {\"from\": " << json_number(fit.from_rotations) << ", \"to\": " << json_number(fit.to_rotations)
    << ", \"holdout_from\": " << json_number(fit.holdout_from_rotations) << ", \"holdout_to\": "
    << json_number(fit.holdout_to_rotations) << "}}";
  return o.str();
}

}  // namespace drumseg::coupling
