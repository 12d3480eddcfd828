#include "coupling/fit_record.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace drumseg::coupling {

namespace {

std::string group(const std::string& model) { return "/fits/" + model; }

std::vector<double> doubles_or_empty(const fields::h5::File& run, const std::string& path) {
  return run.exists(path) ? run.read<double>(path) : std::vector<double>{};
}

}  // namespace

void write_fit(fields::h5::File& run, const FitRecord& fit) {
  const std::string g = group(fit.model);
  run.remove(g);
  run.create_group(g);
  run.set_attr(g, "model", fit.model);
  run.set_attr(g, "cells", static_cast<std::int64_t>(fit.cells));
  run.set_attr(g, "length", fit.length);
  // Names and values side by side, in the model's own order; each value is also an attribute
  // of /parameters for a reader browsing the file.
  std::string names;
  std::vector<double> values;
  run.create_group(g + "/parameters");
  for (const auto& [name, value] : fit.parameters) {
    names += (names.empty() ? "" : ",") + name;
    values.push_back(value);
    run.set_attr(g + "/parameters", name, value);
  }
  run.write_string(g + "/parameter_names", names);
  run.write(g + "/parameter_values", values);
  const auto n = static_cast<hsize_t>(fit.fitted.size());
  for (std::size_t i = 0; i < fit.fitted.size(); ++i) {
    const std::string p = g + "/fitted/" + fit.fitted[i];
    run.create_group(p);
    run.set_attr(p, "index", static_cast<std::int64_t>(i));
    run.set_attr(p, "value", fit.values.at(i));
    run.set_attr(p, "stderr", fit.stderrs.at(i));
    run.set_attr(p, "lower", fit.lower.at(i));
    run.set_attr(p, "upper", fit.upper.at(i));
    run.set_attr(p, "status", fit.status.at(i));
  }
  run.set_attr(g, "interval_method", fit.interval_method);
  run.set_attr(g, "noise_model", fit.noise_model);
  run.set_attr(g, "noise_scale", fit.noise_scale);
  run.set_attr(g, "frame_correlation", fit.frame_correlation);
  run.set_attr(g, "effective_observations", fit.effective_observations);
  run.set_attr(g, "criterion_observations", static_cast<std::int64_t>(fit.criterion_observations));
  run.set_attr(g, "dynamics_determined", static_cast<std::int64_t>(fit.dynamics_determined()));
  if (n > 0) run.write(g + "/correlation", fit.correlation, {n, n});
  run.set_attr(g, "from_rotations", fit.from_rotations);
  run.set_attr(g, "to_rotations", fit.to_rotations);
  run.set_attr(g, "holdout_from_rotations", fit.holdout_from_rotations);
  run.set_attr(g, "holdout_to_rotations", fit.holdout_to_rotations);
  run.set_attr(g, "observations", static_cast<std::int64_t>(fit.observations));
  run.set_attr(g, "misfit", fit.misfit);
  run.set_attr(g, "aic", fit.aic);
  run.set_attr(g, "bic", fit.bic);
  run.set_attr(g, "holdout_error", fit.holdout_error);
  run.set_attr(g, "converged", static_cast<std::int64_t>(fit.converged));
  run.set_attr(g, "iterations", static_cast<std::int64_t>(fit.iterations));
  const auto frames = static_cast<hsize_t>(fit.rotations.size());
  const auto cells = static_cast<hsize_t>(fit.cells);
  run.write(g + "/rotations", fit.rotations);
  if (!fit.observed.empty()) run.write(g + "/observed", fit.observed, {frames, cells});
  if (!fit.fitted_field.empty()) run.write(g + "/fitted_field", fit.fitted_field, {frames, cells});
  if (!fit.residual.empty()) run.write(g + "/residual", fit.residual, {frames, cells});
  run.write(g + "/end_state", fit.end_state);
  run.set_attr(g + "/end_state", "rotations", fit.end_state_rotations);
  if (!fit.x_estimate.empty()) {
    std::string scales;
    for (const std::string& s : fit.fitted_scales) scales += (scales.empty() ? "" : ",") + s;
    run.write_string(g + "/fitted_scales", scales);
    const auto nx = static_cast<hsize_t>(fit.x_estimate.size());
    run.write(g + "/x_estimate", fit.x_estimate);
    run.write(g + "/x_covariance", fit.x_covariance, {nx, nx});
  }
}

FitRecord read_fit(const fields::h5::File& run, const std::string& model) {
  const std::string g = group(model);
  if (!run.exists(g)) throw std::invalid_argument(run.path() + ": no fit of " + model + " (run drumseg fit first)");
  FitRecord fit;
  fit.model = run.attr_string(g, "model");
  fit.cells = static_cast<int>(run.attr_int(g, "cells"));
  fit.length = run.attr_double(g, "length");
  const auto values = run.read<double>(g + "/parameter_values");
  std::istringstream names_in(run.read_string(g + "/parameter_names"));
  std::string name;
  for (std::size_t i = 0; std::getline(names_in, name, ',') && i < values.size(); ++i)
    fit.parameters.emplace_back(name, values[i]);
  const auto names = run.exists(g + "/fitted") ? run.children(g + "/fitted") : std::vector<std::string>{};
  fit.fitted.resize(names.size());
  fit.values.resize(names.size());
  fit.stderrs.resize(names.size());
  fit.lower.resize(names.size());
  fit.upper.resize(names.size());
  fit.status.resize(names.size());
  for (const std::string& name : names) {
    const std::string p = g + "/fitted/" + name;
    const auto i = static_cast<std::size_t>(run.attr_int(p, "index"));
    fit.fitted.at(i) = name;
    fit.values.at(i) = run.attr_double(p, "value");
    fit.stderrs.at(i) = run.attr_double(p, "stderr");
    // A record written before fits said what they determined claims nothing.
    const bool judged = run.has_attr(p, "status");
    fit.lower.at(i) = judged ? run.attr_double(p, "lower") : std::nan("");
    fit.upper.at(i) = judged ? run.attr_double(p, "upper") : std::nan("");
    fit.status.at(i) = judged ? run.attr_string(p, "status") : "undetermined";
  }
  const auto text = [&](const char* name) { return run.has_attr(g, name) ? run.attr_string(g, name) : std::string("unknown"); };
  const auto number = [&](const char* name) { return run.has_attr(g, name) ? run.attr_double(g, name) : std::nan(""); };
  fit.interval_method = text("interval_method");
  fit.noise_model = text("noise_model");
  fit.noise_scale = number("noise_scale");
  fit.frame_correlation = number("frame_correlation");
  fit.effective_observations = number("effective_observations");
  fit.criterion_observations = run.has_attr(g, "criterion_observations") ? static_cast<long>(run.attr_int(g, "criterion_observations")) : 0;
  fit.correlation = doubles_or_empty(run, g + "/correlation");
  fit.from_rotations = run.attr_double(g, "from_rotations");
  fit.to_rotations = run.attr_double(g, "to_rotations");
  fit.holdout_from_rotations = run.attr_double(g, "holdout_from_rotations");
  fit.holdout_to_rotations = run.attr_double(g, "holdout_to_rotations");
  fit.observations = static_cast<long>(run.attr_int(g, "observations"));
  fit.misfit = run.attr_double(g, "misfit");
  fit.aic = run.attr_double(g, "aic");
  fit.bic = run.attr_double(g, "bic");
  fit.holdout_error = run.attr_double(g, "holdout_error");
  fit.converged = run.attr_int(g, "converged") != 0;
  fit.iterations = static_cast<int>(run.attr_int(g, "iterations"));
  fit.rotations = run.read<double>(g + "/rotations");
  fit.observed = doubles_or_empty(run, g + "/observed");
  fit.fitted_field = doubles_or_empty(run, g + "/fitted_field");
  fit.residual = doubles_or_empty(run, g + "/residual");
  fit.end_state = run.read<double>(g + "/end_state");
  fit.end_state_rotations = run.attr_double(g + "/end_state", "rotations");
  if (run.exists(g + "/fitted_scales")) {
    std::istringstream scales(run.read_string(g + "/fitted_scales"));
    for (std::string s; std::getline(scales, s, ',');) fit.fitted_scales.push_back(s);
  }
  fit.x_estimate = doubles_or_empty(run, g + "/x_estimate");
  fit.x_covariance = doubles_or_empty(run, g + "/x_covariance");
  return fit;
}

bool FitRecord::dynamics_determined() const { return undetermined_reason().empty(); }

std::string FitRecord::undetermined_reason() const {
  if (!converged) return "the fit of " + model + " did not converge (" + std::to_string(iterations) + " iterations)";
  if (fitted.empty()) return "the fit of " + model + " fitted no dynamics";
  std::string open;
  for (std::size_t i = 0; i < fitted.size(); ++i)
    if (status.at(i) != "determined") open += (open.empty() ? "" : ", ") + fitted[i] + " " + status[i];
  return open.empty() ? "" : "the data do not determine the dynamics of " + model + ": " + open;
}

std::vector<std::string> fitted_models(const fields::h5::File& run) {
  return run.exists("/fits") ? run.children("/fits") : std::vector<std::string>{};
}

}  // namespace drumseg::coupling
