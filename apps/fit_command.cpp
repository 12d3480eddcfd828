#include "apps/commands.hpp"

#include "coupling/fit.hpp"
#include "coupling/fit_options.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

namespace drumseg::apps {

namespace {

void print_fit(const coupling::FitRecord& f, const coupling::Observations& obs) {
  std::printf("model %s: window rotations %.4g to %.4g, held out %.4g to %.4g, %ld residuals\n", f.model.c_str(),
              f.from_rotations, f.to_rotations, f.holdout_from_rotations, f.holdout_to_rotations, f.observations);
  std::printf("  %-14s %-12s %-10s  2-sigma interval (%s; open: -)\n", "parameter", "value", "stderr", f.interval_method.c_str());
  const auto bound = [](double v) { return std::isnan(v) ? std::string("-") : coupling::json_number(v); };
  for (std::size_t i = 0; i < f.fitted.size(); ++i)
    std::printf("  %-14s %-12.6g %-10.3g  [%s, %s] %s\n", f.fitted[i].c_str(), f.values[i], f.stderrs[i],
                bound(f.lower[i]).c_str(), bound(f.upper[i]).c_str(), f.status[i].c_str());
  std::printf("noise: %s, residual rms %.3g of it, frames' correlation %.3g (%ld c residuals, %.0f independent)\n",
              f.noise_model.c_str(), f.noise_scale, f.frame_correlation, f.criterion_observations, f.effective_observations);
  std::printf("misfit %.4g (c_small rms; frame noise %.4g), held-out error %.4g, AIC %.6g, BIC %.6g (c_small)\n", f.misfit,
              obs.small.noise, f.holdout_error, f.aic, f.bic);
  std::printf("%s after %d iterations; %s; written to /fits/%s\n", f.converged ? "converged" : "NOT converged", f.iterations,
              f.dynamics_determined() ? "dynamics determined" : f.undetermined_reason().c_str(), f.model.c_str());
}

void run_fit(const coupling::FitCommandOptions& opt) {
  const coupling::FitOptions fit_options = coupling::fit_options(opt, opt.model);
  fields::h5::File run = coupling::open_run(opt.run);
  const coupling::Observations obs = coupling::read_observations(run, opt.phi_mid, opt.phi_amp);
  const coupling::FitRecord f = coupling::fit(obs, fit_options);
  if (fit_options.levenberg.on_iteration) std::cerr << "\n";
  coupling::write_fit(run, f);
  run.close();
  if (opt.json) std::printf("%s\n", coupling::fit_json(f, obs).c_str());
  else print_fit(f, obs);
}

void add_fit(CLI::App& app) {
  auto opt = std::make_shared<coupling::FitCommandOptions>();
  CLI::App* cmd = app.add_subcommand("fit", "Fit a continuum model to a run's slice fields; writes /fits/<model>");
  cmd->add_option("--model", opt->model, "Model to fit (cahn_hilliard, aranson_tsimring, core_mediated)")->required();
  coupling::add_fit_options(*cmd, *opt);
  cmd->callback([opt]() { guarded("fit", [&] { run_fit(*opt); }); });
}

const CommandRegistration registration{42, add_fit};

}  // namespace

}  // namespace drumseg::apps
