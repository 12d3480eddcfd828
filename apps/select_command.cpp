#include "apps/commands.hpp"

#include "coupling/fit_options.hpp"
#include "coupling/select.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

namespace drumseg::apps {

namespace {

void run_select(const coupling::FitCommandOptions& opt) {
  coupling::FitOptions options = coupling::fit_options(opt, "");
  options.levenberg.on_iteration = coupling::fit_progress("drumseg select", options.levenberg.max_iterations);
  fields::h5::File run = coupling::open_run(opt.run);
  const coupling::Observations obs = coupling::read_observations(run, opt.phi_mid, opt.phi_amp);
  coupling::resolve_window(obs, options);  // a bad window is reported once, before any fit
  const auto start = std::chrono::steady_clock::now();
  const coupling::Selection s = coupling::select_model(obs, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (isatty(STDERR_FILENO)) std::cerr << "\n";
  coupling::write_selection(run, s);
  run.close();
  if (s.chosen.empty()) throw std::runtime_error("no model could be fitted: " + s.ranking.front().error);
  if (opt.json) {
    std::string json = coupling::selection_json(s);
    json.insert(json.size() - 1, ", \"seconds\": " + std::to_string(seconds));
    std::printf("%s\n", json.c_str());
    return;
  }
  std::printf("%-18s %12s %14s %10s %5s  %s\n", "model", "AIC(c_small)", "held-out err", "misfit", "k", "fit");
  for (const coupling::Candidate& c : s.ranking) {
    if (c.ok)
      std::printf("%-18s %12.6g %14.4g %10.4g %5d  %s\n", c.model.c_str(), c.aic_small, c.fit.holdout_error, c.fit.misfit,
                  c.parameters,
                  !c.fit.converged ? "NOT converged: not ranked"
                  : c.model == coupling::kFrozen ? "baseline, no dynamics"
                  : c.fit.dynamics_determined() ? "dynamics determined"
                                                : "dynamics not determined");
    else
      std::printf("%-18s failed: %s\n", c.model.c_str(), c.error.c_str());
  }
  std::printf("chosen: %s (%s); %.1f s; fits written to /fits/<model>\n", s.chosen.c_str(), s.reason.c_str(), seconds);
  std::printf("AIC %s\n", s.margin_source.c_str());
}

void add_select(CLI::App& app) {
  auto opt = std::make_shared<coupling::FitCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "select", "Fit every continuum model on the same window and choose the simplest the data support; writes /fits");
  coupling::add_fit_options(*cmd, *opt);
  cmd->callback([opt]() { guarded("select", [&] { run_select(*opt); }); });
}

const CommandRegistration registration{43, add_select};

}  // namespace

}  // namespace drumseg::apps
