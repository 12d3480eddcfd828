// The command-line options `drumseg fit` and `drumseg select` share, and what they build from
// them. Header-only on CLI11, for apps/ (the coupling library itself does not use CLI11).
#pragma once

#include "coupling/fit.hpp"
#include "fields/number.hpp"

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace drumseg::coupling {

struct FitCommandOptions {
  std::string run, model, jacobian = "cvodes", intervals = "profile";
  std::optional<double> from, to, holdout_to, phi_mid, phi_amp;
  std::vector<std::string> start;
  bool json = false;
};

inline void add_fit_options(CLI::App& cmd, FitCommandOptions& o) {
  cmd.add_option("run", o.run, "Run file (HDF5, DEM or continuum); the fit is written into it")->required();
  cmd.add_option("--from", o.from, "First rotation of the fit window (default: radial segregation settled)");
  cmd.add_option("--to", o.to, "Last rotation of the fit window (default: 2/3 of the way to --holdout-to)");
  cmd.add_option("--holdout-to", o.holdout_to, "Last rotation of the held-out window (default: the last frame)");
  cmd.add_option("--jacobian", o.jacobian, "cvodes (forward sensitivities) or fd (central differences)")
      ->check(CLI::IsMember({"cvodes", "fd"}));
  cmd.add_option("--intervals", o.intervals,
                 "profile (profile likelihood, the default) or curvature (the profiled covariance alone: faster)")
      ->check(CLI::IsMember({"profile", "curvature"}));
  cmd.add_option("--start", o.start, "Start (or held) value of a model parameter: name=value (repeatable)");
  cmd.add_option("--phi-mid", o.phi_mid, "c_small of u = 0 (default: from the run, docs/coupling.md)");
  cmd.add_option("--phi-amp", o.phi_amp, "c_small per unit of u (default: from the run)");
  cmd.add_flag("--json", o.json, "Machine-readable output");
}

inline double parse_value(const std::string& key, const std::string& text) {
  if (const std::optional<double> v = fields::whole_number(text)) return *v;
  throw std::invalid_argument("--start " + key + ": not a number: " + text);
}

// Progress on stderr when it is a terminal: the iteration, the cost and a bound on the time left
// (the iteration limit at the mean time per iteration so far).
inline std::function<void(int, double)> fit_progress(const std::string& label, int max_iterations) {
  if (!isatty(STDERR_FILENO)) return {};
  const auto start = std::chrono::steady_clock::now();
  return [=](int iteration, double cost) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "\r%s: iteration %d (at most %d), cost %.6g, %.1f s, ETA <= %.0f s   ", label.c_str(),
                 iteration, max_iterations, cost, elapsed, elapsed / iteration * (max_iterations - iteration));
    std::fflush(stderr);
  };
}

inline FitOptions fit_options(const FitCommandOptions& o, const std::string& model) {
  FitOptions f;
  f.model = model;
  f.from = o.from;
  f.to = o.to;
  f.holdout_to = o.holdout_to;
  f.jacobian = o.jacobian == "fd" ? JacobianMethod::differences : JacobianMethod::sensitivities;
  f.profile = o.intervals == "profile";
  for (const std::string& s : o.start) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument("--start " + s + ": expected name=value");
    f.start.emplace_back(s.substr(0, eq), parse_value(s.substr(0, eq), s.substr(eq + 1)));
  }
  f.levenberg.on_iteration = fit_progress("drumseg fit " + model, f.levenberg.max_iterations);
  return f;
}

inline fields::h5::File open_run(const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::invalid_argument(path + ": no such file");
  return fields::h5::File::open(path, fields::h5::File::Mode::read_write);
}

}  // namespace drumseg::coupling
