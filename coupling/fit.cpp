#include "coupling/fit.hpp"

#include "continuum/registry.hpp"
#include "fields/slice_noise.hpp"

// GCC 12 reports Eigen's AVX-512 reductions as (maybe) uninitialized (a false positive inside the
// compiler's own intrinsics header) wherever they are inlined.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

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
std::vector<FittedParameter> fitted_parameters(const Model& m, const Observations& obs, const FitOptions& options) {
  std::vector<std::string> names{"D0", "xi", "eta"};
  if (m.name() == "aranson_tsimring") {
    names.insert(names.end(), {"theta_c", "alpha", "gamma"});
    // theta0 is set apart from theta_c only by the measured angle itself.
    if (obs.angle) names.push_back("theta0");
  } else if (m.name() == "core_mediated") {
    names.insert(names.end(), {"chi", "core_range", "exchange_rate"});
    if (obs.core) names.push_back("core_lifetime");
  } else if (m.name() == "radial_core") {
    names.insert(names.end(), {"chi", "core_range", "exchange_rate", "core_diffusivity"});
    // The core's own excess is seen only where the core is measured.
    if (obs.core) names.push_back("core_excess");
  }
  const bool plateau = options.plateau == Plateau::fitted || (options.plateau == Plateau::automatic && !obs.small.sigma.empty());
  if (plateau) names.push_back("phi_amp");
  if (options.fitted) names = *options.fitted;
  std::vector<FittedParameter> out;
  for (const std::string& n : names) {
    if (m.parameter_index(n) < 0) throw std::invalid_argument("fitted parameter " + n + ": not a parameter of " + std::string(m.name()));
    const Parameter& q = m.parameter_list().at(m.parameter_index(n));
    using S = FittedParameter::Scale;
    // core_mediated reads chi only through chi^2 (w scales with chi): the cost is flat in chi and in
    // log chi at chi = 0, which holds the minimisation in the uncoupled model. Its core's lag ~1 /
    // exchange_rate vanishes smoothly in the fast limit, where the cost is flat in log rate.
    const bool positive = q.rule == Parameter::Rule::positive || q.rule == Parameter::Rule::non_negative;
    const bool squared = n == "chi" && m.name() == "core_mediated";
    out.push_back({n, squared ? S::square : n == "exchange_rate" ? S::reciprocal : positive ? S::log : S::linear});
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
  } else if (m.name() == "radial_core") {
    // The core conducts 20 times the shell's D0 (the model's default ratio) over a drum's eighth.
    m.set_parameter("core_range", obs.length / 8);
    m.set_parameter("exchange_rate", 10 / span);
    m.set_parameter("core_diffusivity", 20 * 4 * xi * xi / span);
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

double FittedParameter::reach(double x_hat) const {
  return scale == Scale::log ? std::log(1000.0) : 10 * std::max(1.0, std::abs(x_hat));
}

const char* scale_name(FittedParameter::Scale s) {
  using S = FittedParameter::Scale;
  switch (s) {
    case S::log: return "log";
    case S::square: return "square";
    case S::reciprocal: return "reciprocal";
    case S::linear: break;
  }
  return "linear";
}

FittedParameter::Scale scale_from_name(const std::string& name) {
  using S = FittedParameter::Scale;
  for (S s : {S::linear, S::log, S::square, S::reciprocal})
    if (name == scale_name(s)) return s;
  throw std::invalid_argument("unknown parameter scale '" + name + "'");
}

const char* determination_name(Determination d) {
  switch (d) {
    case Determination::determined: return "determined";
    case Determination::bounded: return "bounded";
    case Determination::undetermined: break;
  }
  return "undetermined";
}

Determination determination_from_name(const std::string& name) {
  for (Determination d : {Determination::determined, Determination::bounded, Determination::undetermined})
    if (name == determination_name(d)) return d;
  throw std::invalid_argument("not a determination: " + name);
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
  helper_ = continuum::make_model(options.model, continuum::Grid{obs.cells, obs.length});
  default_start(*model_, obs, window_);
  for (const auto& [name, value] : options.start) {
    if (model_->parameter_index(name) < 0)
      throw std::invalid_argument("--start " + name + ": not a parameter of " + options.model);
    model_->set_parameter(name, value);
  }
  fitted_ = fitted_parameters(*model_, obs, options);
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
  frames_.push_back(window_.first);
  frames_.insert(frames_.end(), window_.frames.begin(), window_.frames.end());
  for (std::size_t k = 0; k < observed_.size(); ++k) {
    std::vector<long> last(obs.cells, -1);
    for (int f : frames_)
      for (int i = 0; i < obs.cells; ++i) {
        const std::size_t at = static_cast<std::size_t>(f) * obs.cells + i;
        if (std::isnan(observed_[k]->values[at])) {
          last[i] = -1;
          continue;
        }
        const double sigma = observed_[k]->sigma_at(at);
        if (!(sigma > 0)) throw std::invalid_argument("the " + observed_[k]->name + " field has an entry of zero noise");
        const double volume = observed_[k]->volume.empty() ? 0.0 : observed_[k]->volume[at];
        entries_.push_back({sigma, last[i], observed_[k]->correlation, volume});
        last[i] = static_cast<long>(entries_.size()) - 1;
      }
    if (k == 0) small_residuals_ = entries_.size();
  }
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
  r.reserve(entries_.size());
  for (std::size_t k = 0; k < observed_.size(); ++k) {
    const int which = output_index(*model_, field_names_[k]);
    for (std::size_t j = 0; j < frames_.size(); ++j) {
      model_->output_field(which, tr.times[j], tr.y[j].data(), out.data());
      const double* o = observed_[k]->values.data() + static_cast<std::size_t>(frames_[j]) * obs_.cells;
      for (int i = 0; i < obs_.cells; ++i)
        if (!std::isnan(o[i])) r.push_back(out[i] - o[i]);
    }
  }
  whiten(r);
  return r;
}

double FitProblem::small_log_sigma() const {
  double s = 0;
  for (std::size_t m = 0; m < small_residuals_; ++m) s += std::log(entries_[m].sigma);
  return s;
}

bool FitProblem::weights_follow_model() const { return !obs_.small.volume.empty() && obs_.small.volume_ratio > 0; }

bool FitProblem::reweight(const std::vector<double>& x, LeastSquaresEvaluation* at_x) {
  const double ratio = obs_.small.volume_ratio;
  if (!weights_follow_model()) return false;
  const std::vector<Entry> before = entries_;
  const continuum::Trajectory tr = trajectory(x, false);
  std::vector<double> c(obs_.cells);
  std::size_t m = 0;
  for (std::size_t j = 0; j < frames_.size(); ++j) {
    model_->output_field(0, tr.times[j], tr.y[j].data(), c.data());
    const double* o = obs_.small.values.data() + static_cast<std::size_t>(frames_[j]) * obs_.cells;
    for (int i = 0; i < obs_.cells; ++i) {
      if (std::isnan(o[i])) continue;
      Entry& e = entries_[m++];
      // Kept off the pure ends, where a model's c of 0 or 1 would claim an exact observation.
      const double cm = std::clamp(c[i], 1e-3, 1 - 1e-3);
      if (e.volume > 0) e.sigma = std::sqrt(fields::volume_fraction_variance(cm, e.volume, 1, ratio));
    }
  }
  if (at_x) {
    // The whitening is linear in the raw residuals: undone with the old weights, redone with the new.
    const auto rewhiten = [&](std::vector<double>& r) {
      for (std::size_t i = 0; i < r.size(); ++i) {
        const Entry& b = before[i];
        if (b.previous >= 0 && b.rho > 0) r[i] = r[i] * std::sqrt(1 - b.rho * b.rho) + b.rho * r[static_cast<std::size_t>(b.previous)];
      }
      for (std::size_t i = 0; i < r.size(); ++i) r[i] *= before[i].sigma;
      whiten(r);
    };
    rewhiten(at_x->residual);
    for (std::vector<double>& col : at_x->jacobian) rewhiten(col);
    if (!at_x->jacobian.empty() && !start_columns_.empty())
      start_columns_.assign(at_x->jacobian.begin() + static_cast<std::ptrdiff_t>(fitted_.size()), at_x->jacobian.end());
  } else {
    start_columns_.clear();  // whitened with the weights before
  }
  return true;
}

void FitProblem::whiten(std::vector<double>& r) const {
  for (std::size_t m = 0; m < r.size(); ++m) r[m] /= entries_[m].sigma;
  // Backwards, so that each entry's predecessor is still the unwhitened one.
  for (std::size_t m = r.size(); m-- > 0;) {
    const Entry& e = entries_[m];
    if (e.previous >= 0 && e.rho > 0) r[m] = (r[m] - e.rho * r[static_cast<std::size_t>(e.previous)]) / std::sqrt(1 - e.rho * e.rho);
  }
}

continuum::Trajectory FitProblem::sensitivity_solve(const std::vector<double>& times, const std::vector<std::string>& names,
                                                    const std::vector<std::vector<double>>& dy0) {
  // Always the same two halves of the sensitivities, each integrated with its own copy of the
  // state (and its own steps), so the result does not depend on whether the halves run on two
  // cores or one after the other.
  const std::size_t half = names.size() >= kSplitSensitivities ? names.size() / 2 : names.size();
  const auto part = [&](Model& m, std::size_t from, std::size_t to) {
    const auto b = static_cast<std::ptrdiff_t>(from), e = static_cast<std::ptrdiff_t>(to);
    return continuum::solve(m, y0_, t0(), times, options_.solver, {names.begin() + b, names.begin() + e},
                            {dy0.begin() + b, dy0.begin() + e});
  };
  if (half == names.size()) return part(*model_, 0, half);
  std::copy_n(model_->parameter_values(), model_->parameter_list().size(), helper_->parameter_values());
  continuum::Trajectory second;
  std::exception_ptr failure;
  const auto run_second = [&] {
    try {
      second = part(*helper_, half, names.size());
    } catch (...) {
      failure = std::current_exception();
    }
  };
  std::thread worker;
  if (std::thread::hardware_concurrency() > 1) worker = std::thread(run_second);
  continuum::Trajectory first;
  try {
    first = part(*model_, 0, half);
  } catch (...) {
    if (worker.joinable()) worker.join();
    throw;
  }
  if (worker.joinable()) worker.join();
  else run_second();
  if (failure) std::rethrow_exception(failure);
  first.parameters.insert(first.parameters.end(), second.parameters.begin(), second.parameters.end());
  for (auto& d : second.dy_dp) first.dy_dp.push_back(std::move(d));
  return first;
}

LeastSquaresEvaluation FitProblem::evaluate(const std::vector<double>& x, Jacobian need, JacobianMethod method) {
  LeastSquaresEvaluation e;
  e.residual = residuals(trajectory(x, false));
  if (need == Jacobian::none) return e;
  const std::size_t np = fitted_.size();
  // Reused only near the parameters they were integrated at: far from them (the minimisation's
  // first steps) they would point the steps elsewhere.
  bool reuse = need == Jacobian::updated && method == JacobianMethod::sensitivities && !start_columns_.empty();
  for (std::size_t k = 0; k < x.size() && reuse; ++k)
    reuse = std::abs(x[k] - start_columns_at_[k]) <= (k < np ? kReuseDistance : kProfileReuseDistance);
  // The columns integrated: the model parameters' only where the start profile's are reused.
  const std::size_t nx = reuse ? np : x.size();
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
      const auto ru = residuals(trajectory(up, false)), rd = residuals(trajectory(down, false));  // whitened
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
    tr = sensitivity_solve(times, names, dy0);
  } catch (const continuum::SolveError& error) {
    fallback_reason_ = error.what();
    // The sensitivities' corrector can fail at parameters where the state alone integrates
    // (extreme values far from the data); difference quotients still work there.
    ++sensitivity_fallbacks_;
    return evaluate(x, Jacobian::exact, JacobianMethod::differences);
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
      for (std::size_t j = 0; j < frames_.size(); ++j) {
        const double t = tr.times[j];
        const auto& y = tr.y[j];
        const auto& s = tr.dy_dp[k][j];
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
        const double* o = observed_[f]->values.data() + static_cast<std::size_t>(frames_[j]) * obs_.cells;
        for (int i = 0; i < obs_.cells; ++i)
          if (!std::isnan(o[i])) col.push_back(dout[i] * chain);
      }
    }
    whiten(col);
  }
  if (reuse) {
    e.jacobian.insert(e.jacobian.end(), start_columns_.begin(), start_columns_.end());
    e.approximate = true;
  } else {
    start_columns_.assign(e.jacobian.begin() + static_cast<std::ptrdiff_t>(np), e.jacobian.end());
    start_columns_at_ = x;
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

std::vector<double> profiled_covariance(const std::vector<std::vector<double>>& jacobian, std::size_t k, double scale) {
  const std::size_t nx = jacobian.size(), n = nx ? jacobian[0].size() : 0, m = nx - k;
  Eigen::MatrixXd j(n, nx);
  for (std::size_t c = 0; c < nx; ++c)
    for (std::size_t r = 0; r < n; ++r) j(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = jacobian[c][r];
  const Eigen::MatrixXd a = j.transpose() * j;
  const auto K = static_cast<Eigen::Index>(k), M = static_cast<Eigen::Index>(m);
  Eigen::MatrixXd schur = a.topLeftCorner(K, K);
  if (m > 0) {
    // A_uu^+ from its eigen-decomposition; eigenvalues below 1e-12 of the largest are the
    // directions of the start state the data do not see, dropped rather than inverted.
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eu(a.bottomRightCorner(M, M));
    const Eigen::VectorXd lu = eu.eigenvalues();
    const double cut = 1e-12 * std::max(lu.maxCoeff(), 0.0);
    Eigen::VectorXd inv = Eigen::VectorXd::Zero(M);
    for (Eigen::Index i = 0; i < M; ++i)
      if (lu(i) > cut) inv(i) = 1 / lu(i);
    const Eigen::MatrixXd w = eu.eigenvectors().transpose() * a.bottomLeftCorner(M, K);
    schur -= w.transpose() * inv.asDiagonal() * w;
  }
  std::vector<double> cov(k * k, 0.0);
  if (k == 0) return cov;
  // In units of its diagonal, so that a flat direction is recognised whatever the parameters' scales.
  Eigen::VectorXd d(K);
  for (Eigen::Index i = 0; i < K; ++i) d(i) = schur(i, i) > 0 ? 1 / std::sqrt(schur(i, i)) : 0;
  const Eigen::MatrixXd unit = d.asDiagonal() * schur * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(unit);
  const Eigen::VectorXd l = es.eigenvalues();
  const Eigen::MatrixXd v = es.eigenvectors();
  std::vector<bool> flat(k, false);
  Eigen::MatrixXd pinv = Eigen::MatrixXd::Zero(K, K);
  for (Eigen::Index e = 0; e < K; ++e) {
    // Relative to the unit diagonal: a direction constrained 1e6 times less than the parameters
    // alone are (a correlation of 1 - 5e-13) is not determined in double precision.
    if (l(e) > 1e-12) {
      pinv += v.col(e) * v.col(e).transpose() / l(e);
      continue;
    }
    for (Eigen::Index i = 0; i < K; ++i)
      if (std::abs(v(i, e)) > 1e-3) flat[static_cast<std::size_t>(i)] = true;
  }
  for (std::size_t i = 0; i < k; ++i) {
    if (d(static_cast<Eigen::Index>(i)) == 0) flat[i] = true;
    for (std::size_t q = 0; q < k; ++q) {
      const auto I = static_cast<Eigen::Index>(i), Q = static_cast<Eigen::Index>(q);
      cov[i * k + q] = flat[i] || flat[q] ? (i == q ? std::numeric_limits<double>::infinity() : std::nan(""))
                                          : scale * d(I) * pinv(I, Q) * d(Q);
    }
  }
  return cov;
}

std::vector<double> joint_covariance(const std::vector<std::vector<double>>& jacobian, double scale) {
  const std::size_t nx = jacobian.size(), n = nx ? jacobian[0].size() : 0;
  const auto N = static_cast<Eigen::Index>(nx);
  Eigen::MatrixXd j(static_cast<Eigen::Index>(n), N);
  for (std::size_t c = 0; c < nx; ++c)
    for (std::size_t r = 0; r < n; ++r) j(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = jacobian[c][r];
  const Eigen::MatrixXd a = j.transpose() * j;
  Eigen::VectorXd d(N);
  for (Eigen::Index i = 0; i < N; ++i) d(i) = a(i, i) > 0 ? 1 / std::sqrt(a(i, i)) : 0;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(d.asDiagonal() * a * d.asDiagonal());
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(N);
  for (Eigen::Index e = 0; e < N; ++e)
    if (es.eigenvalues()(e) > 1e-12) inv(e) = 1 / es.eigenvalues()(e);
  const Eigen::MatrixXd c = scale * d.asDiagonal() * es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose() * d.asDiagonal();
  std::vector<double> out(nx * nx);
  for (std::size_t r = 0; r < nx; ++r)
    for (std::size_t q = 0; q < nx; ++q) out[r * nx + q] = c(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(q));
  return out;
}

namespace {

double squared_norm(const std::vector<double>& r) {
  double s = 0;
  for (double v : r) s += v * v;
  return s;
}

// One side of the profile-likelihood interval of fitted variable a: the x_a at which the cost,
// minimised over every other variable, rises by `rise` above `cost`; NaN when it does not within
// the reach (or before x_a's bound). Bracketed by steps from the curvature's sigma, then secants.
double profile_bound(FitProblem& problem, const LevenbergResult& best, std::size_t a, int side, double sigma,
                     double rise, const FitOptions& options) {
  const FittedParameter& q = problem.fitted()[a];
  const double x_hat = best.x[a], reach = q.reach(x_hat), floor = q.lower_x();
  const std::size_t nx = best.x.size();
  std::vector<double> lower = problem.lower_bounds();
  lower.erase(lower.begin() + static_cast<std::ptrdiff_t>(a));
  // Warm starts: the other variables' linear response to a shift of x_a (the conditional mean).
  const std::vector<std::vector<double>>& jac = best.at_x.jacobian;
  std::vector<double> response(nx, 0.0);
  {
    const std::size_t n = jac[a].size();
    Eigen::MatrixXd jo(n, nx - 1);
    Eigen::VectorXd ja(n);
    for (std::size_t r = 0; r < n; ++r) {
      ja(static_cast<Eigen::Index>(r)) = jac[a][r];
      for (std::size_t c = 0, o = 0; c < nx; ++c)
        if (c != a) jo(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(o++)) = jac[c][r];
    }
    const Eigen::VectorXd shift = jo.completeOrthogonalDecomposition().solve(-ja);
    for (std::size_t c = 0, o = 0; c < nx; ++c)
      if (c != a) response[c] = shift(static_cast<Eigen::Index>(o++));
  }
  LevenbergOptions lm = options.levenberg;
  lm.lower = lower;
  lm.on_iteration = {};
  lm.updated_jacobians = true;  // each point starts near its minimum (warm starts, below)
  // From a warm start a profile point converges in a few iterations where the parameter matters;
  // where it does not, the minimisation wanders along the flat valley: stop and claim nothing.
  lm.max_iterations = std::min(lm.max_iterations, 15);
  // Continuation: each point starts from the previous point's optimum, or from it moved by the
  // linear response, whichever costs less (the linear response of nearly collinear parameters
  // can overshoot far into the nonlinear range).
  std::vector<double> previous = best.x;
  double previous_delta = 0;
  const auto rise_at = [&](double delta) {
    const double xa = x_hat + delta;
    const LeastSquaresProblem sub = [&](const std::vector<double>& y, Jacobian need) {
      std::vector<double> x(y);
      x.insert(x.begin() + static_cast<std::ptrdiff_t>(a), xa);
      LeastSquaresEvaluation e = problem.evaluate(x, need, options.jacobian);
      if (need != Jacobian::none) e.jacobian.erase(e.jacobian.begin() + static_cast<std::ptrdiff_t>(a));
      return e;
    };
    std::vector<double> plain, moved;
    for (std::size_t c = 0; c < nx; ++c)
      if (c != a) {
        plain.push_back(previous[c]);
        moved.push_back(std::max(previous[c] + response[c] * (delta - previous_delta), problem.lower_bounds()[c]));
      }
    const auto cost_of = [&](const std::vector<double>& y) {
      try {
        return squared_norm(sub(y, Jacobian::none).residual);
      } catch (const std::exception&) {
        return std::numeric_limits<double>::infinity();
      }
    };
    try {
      const LevenbergResult r = levenberg_marquardt(sub, cost_of(moved) < cost_of(plain) ? moved : plain, lm);
      // A minimisation that did not converge overstates the profile: no bound is claimed from it.
      if (!r.converged) return std::nan("");
      for (std::size_t c = 0, o = 0; c < nx; ++c) previous[c] = c == a ? xa : r.x[o++];
      previous_delta = delta;
      return std::max(r.cost - best.cost, 0.0);
    } catch (const std::exception&) {
      return std::nan("");  // the model cannot be integrated there: no bound is claimed
    }
  };
  const double limit = side > 0 ? reach : std::min(reach, x_hat - floor);
  double inside = 0, inside_rise = 0;
  double delta = std::isfinite(sigma) && sigma > 0 ? std::min(2 * sigma, limit) : limit / 8;
  for (int step = 0; step < 6; ++step) {
    const double r = rise_at(side * delta);
    if (std::isnan(r)) return r;
    if (r >= rise) {
      // Secant refinements between the last point inside and this one, in sqrt(rise) (linear for
      // a quadratic profile).
      double outside = delta, outside_rise = r;
      for (int refine = 0; refine < 2; ++refine) {
        const double a0 = std::sqrt(inside_rise), a1 = std::sqrt(outside_rise), target = std::sqrt(rise);
        const double guess = inside + (outside - inside) * (target - a0) / (a1 - a0);
        const double rg = rise_at(side * guess);
        if (std::isnan(rg)) break;
        if (rg >= rise) outside = guess, outside_rise = rg;
        else inside = guess, inside_rise = rg;
      }
      const double a0 = std::sqrt(inside_rise), a1 = std::sqrt(outside_rise);
      return x_hat + side * (inside + (outside - inside) * (std::sqrt(rise) - a0) / (a1 - a0));
    }
    inside = delta, inside_rise = r;
    if (delta >= limit) break;
    // Grow towards the bound: by the quadratic extrapolation, at least doubling.
    delta = std::min(limit, delta * std::max(2.0, 1.2 * std::sqrt(rise / std::max(r, 1e-12))));
  }
  return std::nan("");
}

}  // namespace

FitRecord fit(const Observations& obs, const FitOptions& options) {
  FitProblem problem(obs, options);
  const LeastSquaresProblem lsq = [&](const std::vector<double>& x, Jacobian need) {
    return problem.evaluate(x, need, options.jacobian);
  };
  LevenbergOptions levenberg = options.levenberg;
  levenberg.lower = problem.lower_bounds();
  levenberg.updated_jacobians = true;
  levenberg.updated_when_near = true;
  // Passes before the last only set the next one's weights: converged to a chi^2 change of one
  // residual variance (~1 standard error along the flattest direction), on updated Jacobians.
  LevenbergOptions first = levenberg;
  if (problem.weights_follow_model()) first.chi2_tolerance = 1, first.exact_at_end = false;
  LevenbergResult lm = levenberg_marquardt(lsq, problem.start_x(), first);
  // Iteratively reweighted: the counting sigma at the fitted model's c, then the fit again from
  // there (twice: the second pass moves the estimate by a small fraction of its error).
  for (int pass = 0; pass < 2 && problem.reweight(lm.x, &lm.at_x); ++pass)
    lm = levenberg_marquardt(lsq, lm.x, pass == 1 ? levenberg : first, &lm.at_x);
  const Window& w = problem.window();
  // k model parameters, and the start profile's cells as nuisance parameters.
  const std::size_t k = problem.fitted().size(), nx = lm.x.size(), n = lm.at_x.residual.size();

  FitRecord rec;
  rec.model = options.model;
  rec.cells = obs.cells;
  rec.length = obs.length;
  for (const FittedParameter& q : problem.fitted()) rec.fitted.push_back(q.name);
  rec.values = problem.to_parameters(lm.x);
  // The whitened residuals are independent with one common scale s^2 = RSS / (n - nx): the noise
  // in units of the noise model (1 when the random-mixture floor is the whole noise).
  const double s2 = n > nx ? lm.cost / static_cast<double>(n - nx) : std::nan("");
  rec.noise_model = obs.small.sigma.empty() ? "frame differences" : "counts";
  rec.noise_scale = std::sqrt(s2);
  rec.frame_correlation = obs.small.correlation;
  // Covariance in x with the start state profiled out; se(p) = |dp/dx| se(x) (first order), and
  // the correlations are those of x.
  const std::vector<double> cov = profiled_covariance(lm.at_x.jacobian, k, s2);
  rec.stderrs.assign(k, std::nan(""));
  rec.correlation.assign(k * k, std::nan(""));
  std::vector<double> sigma_x(k);
  for (std::size_t a = 0; a < k; ++a) {
    sigma_x[a] = std::sqrt(cov[a * k + a]);
    rec.stderrs[a] = sigma_x[a] * std::abs(problem.fitted()[a].dp_dx(rec.values[a]));
    for (std::size_t b = 0; b < k; ++b) rec.correlation[a * k + b] = cov[a * k + b] / std::sqrt(cov[a * k + a] * cov[b * k + b]);
  }
  // 2-sigma intervals: Delta chi^2 = 4 in units of s^2, by the profile or the curvature.
  const auto profiled = [&](const std::string& name) {
    return options.profile && (options.profiled.empty() ||
                               std::find(options.profiled.begin(), options.profiled.end(), name) != options.profiled.end());
  };
  rec.interval_method = options.profile ? "profile" : "curvature";
  for (std::size_t a = 0; a < k; ++a)
    if (options.profile && !profiled(problem.fitted()[a].name)) rec.interval_method = "profile and curvature";
  for (std::size_t a = 0; a < k; ++a) {
    const FittedParameter& q = problem.fitted()[a];
    const double x_hat = lm.x[a], reach = q.reach(x_hat);
    double lo, hi;
    if (profiled(q.name) && std::isfinite(sigma_x[a])) {
      // (A direction the curvature finds exactly flat is not profiled: undetermined.)
      lo = profile_bound(problem, lm, a, -1, sigma_x[a], 4 * s2, options);
      hi = profile_bound(problem, lm, a, +1, sigma_x[a], 4 * s2, options);
    } else {
      lo = x_hat - 2 * sigma_x[a];
      hi = x_hat + 2 * sigma_x[a];
      if (!(lo > x_hat - reach) || !(lo > q.lower_x())) lo = std::nan("");
      if (!(hi < x_hat + reach)) hi = std::nan("");
    }
    // In p (reciprocal: the order of the bounds flips).
    const auto to_p = [&](double x) { return std::isnan(x) || (q.lower_x() > -1e300 && !(x > 0)) ? std::nan("") : q.from_x(x); };
    double pl = to_p(lo), pu = to_p(hi);
    if (q.scale == FittedParameter::Scale::reciprocal) std::swap(pl, pu);
    rec.lower.push_back(pl);
    rec.upper.push_back(pu);
    const int sides = !std::isnan(lo) + !std::isnan(hi);
    rec.status.push_back(determination_name(sides == 2 ? Determination::determined
                                                        : sides == 1 ? Determination::bounded : Determination::undetermined));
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
  // Information criteria of the whitened c_small residuals alone (the data every model predicts,
  // the same for every model on the same window), one common scale estimated:
  // AIC = -2 ln L + 2k, BIC = -2 ln L + k ln n_c, k counting the start state too (the same for
  // every model).
  const std::size_t nc = problem.small_residuals();
  const double rss_c = squared_norm(std::vector<double>(lm.at_x.residual.begin(), lm.at_x.residual.begin() + static_cast<std::ptrdiff_t>(nc)));
  rec.criterion_observations = static_cast<long>(nc);
  rec.effective_observations = static_cast<double>(nc) * fields::effective_sample_fraction(obs.small.correlation);
  // -2 ln L = n_c ln(RSS_c / n_c) + 2 sum ln sigma + const: the sigma term matters where the
  // weights follow the model's c.
  const double deviance = nc * std::log(rss_c / nc) + 2 * problem.small_log_sigma();
  rec.aic = deviance + 2.0 * nx;
  rec.bic = deviance + nx * std::log(static_cast<double>(nc));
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
  const std::vector<int>& frames = problem.frames();
  for (std::size_t j = 0; j < frames.size(); ++j) {
    rec.rotations.push_back(obs.rotations[frames[j]]);
    compare(frames[j], j, true);
  }
  for (std::size_t j = 0; j < w.holdout.size(); ++j) compare(w.holdout[j], frames.size() + j, false);
  rec.misfit = std::sqrt(sum2 / std::max(count, 1L));
  rec.holdout_error = hold_count > 0 ? std::sqrt(hold2 / hold_count) : std::nan("");
  rec.end_state = tr.y.back();
  rec.end_state_rotations = tr.times.back();
  for (const FittedParameter& q : problem.fitted()) rec.fitted_scales.push_back(scale_name(q.scale));
  rec.x_estimate = lm.x;
  rec.x_covariance = joint_covariance(lm.at_x.jacobian, s2);
  return rec;
}

std::string fit_json(const FitRecord& fit, const Observations& obs) {
  std::ostringstream o;
  o << "{\"model\": \"" << fit.model << "\", \"parameters\": {";
  for (std::size_t i = 0; i < fit.fitted.size(); ++i)
    o << (i ? ", " : "") << "\"" << fit.fitted[i] << "\": {\"value\": " << json_number(fit.values[i])
      << ", \"stderr\": " << json_number(fit.stderrs[i]) << ", \"lower\": " << json_number(fit.lower[i])
      << ", \"upper\": " << json_number(fit.upper[i]) << ", \"status\": \"" << fit.status[i] << "\"}";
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
  o << "], \"interval\": \"" << fit.interval_method << "\", \"dynamics_determined\": "
    << (fit.dynamics_determined() ? "true" : "false") << ", \"noise_model\": \"" << fit.noise_model
    << "\", \"noise_scale\": " << json_number(fit.noise_scale) << ", \"frame_correlation\": "
    << json_number(fit.frame_correlation) << ", \"criterion_observations\": " << fit.criterion_observations
    << ", \"effective_observations\": " << json_number(fit.effective_observations);
  o << ", \"misfit\": " << json_number(fit.misfit) << ", \"noise\": " << json_number(obs.small.noise)
    << ", \"aic\": " << json_number(fit.aic) << ", \"bic\": " << json_number(fit.bic)
    << ", \"holdout_error\": " << json_number(fit.holdout_error) << ", \"converged\": " << (fit.converged ? "true" : "false")
    << ", \"iterations\": " << fit.iterations << ", \"observations\": " << fit.observations
    << ", \"window\": {\"from\": " << json_number(fit.from_rotations) << ", \"to\": " << json_number(fit.to_rotations)
    << ", \"holdout_from\": " << json_number(fit.holdout_from_rotations) << ", \"holdout_to\": "
    << json_number(fit.holdout_to_rotations) << "}}";
  return o.str();
}

}  // namespace drumseg::coupling
