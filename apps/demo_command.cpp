#include "apps/commands.hpp"

#include "demo_scene.hpp"
#include "apps/figures.hpp"
#include "apps/report.hpp"
#include "coupling/compare.hpp"
#include "coupling/fit_record.hpp"
#include "coupling/fit_options.hpp"
#include "coupling/predict.hpp"
#include "coupling/select.hpp"
#include "dem/run.hpp"
#include "fields/h5.hpp"
#include "fields/oscillation.hpp"
#include "fields/run_fields.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>

namespace drumseg::apps {

namespace {

// Numbers as a reader wants them: a few significant digits, not to_string's six decimals.
std::string number(double v, const char* format = "%.4g") {
  char buf[40];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

struct DemoOptions {
  std::string dir = "demo-output";
  std::vector<std::string> overrides;
  int threads = 0;
  double until = 10000;  // rotations of the prediction
  int surrogates = 199;
};

bool terminal() { return isatty(STDERR_FILENO) != 0; }

void step(int k, const std::string& what) { std::cerr << "drumseg demo: [" << k << "/6] " << what << "\n"; }

// The demo's pipeline: each step takes the run file's path and reads or adds to it.

// 1. The DEM run of the built-in scene.
std::string run_dem(const DemoOptions& opt) {
  dem::RunOptions ro;
  ro.scene_path = "demo scene (examples/demo.toml)";
  ro.scene_text = demo_scene_toml;
  ro.overrides = opt.overrides;
  ro.output = opt.dir + "/demo.h5";
  ro.threads = opt.threads;
  ro.overwrite = true;  // the demo's directory is its own
  ro.progress_on_terminal = terminal();
  const dem::RunSummary s = dem::run(ro, std::cerr);
  std::printf("drumseg demo: %lld grains, %.2f rotations, %.3g p-steps/s\n", static_cast<long long>(s.grains), s.rotations,
              s.particle_steps_per_second);
  return ro.output;
}

// 2. The band-oscillation spectra (/spectra), as `drumseg spectrum`.
fields::Oscillation run_spectrum(const std::string& run_file, int surrogates) {
  fields::h5::File run = fields::h5::File::open(run_file, fields::h5::File::Mode::read_write);
  fields::OscillationOptions o;
  o.significance.surrogates = surrogates;
  const bool tty = terminal();
  const fields::Oscillation result =
      fields::analyse_oscillation(fields::read_run_fields(run).small, o, [tty](int done, int total) {
        if (tty && (done % 20 == 0 || done == total)) std::cerr << "\rdrumseg demo: surrogate " << done << "/" << total << std::flush;
        if (tty && done == total) std::cerr << "\n";
      });
  fields::write_spectra(run, result);
  return result;
}

// 3. Model selection: fit every model on the same window and choose the simplest the data
// support (`drumseg select`); writes /fits/<model> and the choice. Returns the chosen model.
std::optional<std::string> select_models(const std::string& run_file) {
  fields::h5::File run = coupling::open_run(run_file);
  const coupling::Observations obs = coupling::read_observations(run, std::nullopt, std::nullopt);
  coupling::FitOptions options = coupling::fit_options(coupling::FitCommandOptions{}, "");
  options.levenberg.on_iteration = coupling::fit_progress("drumseg demo: select", options.levenberg.max_iterations);
  const coupling::Selection s = coupling::select_model(obs, options);
  if (terminal()) std::cerr << "\n";
  coupling::write_selection(run, s);
  for (const coupling::Candidate& c : s.ranking)
    std::cerr << "drumseg demo:   " << c.model
              << (c.ok ? ": AIC(c_small) " + number(c.aic_small, "%.7g") + ", held-out error " +
                             number(c.fit.holdout_error)
                       : ": failed: " + c.error)
              << "\n";
  if (s.chosen.empty()) return std::nullopt;
  std::cerr << "drumseg demo:   chosen " << s.chosen << " (" << s.reason << ")\n";
  return s.chosen;
}

// 4. The long-time prediction of a fitted model (/predictions/<model>), as `drumseg predict`.
coupling::Prediction run_predict(const std::string& run_file, const std::string& model, double until) {
  coupling::PredictRunOptions o;
  o.run = run_file;
  o.model = model;
  o.until = until;
  const bool tty = terminal();
  const auto start = std::chrono::steady_clock::now();
  return coupling::predict_run(o, [&](std::size_t frame, std::size_t frames, double t) {
    if (!tty || (frame % 16 != 0 && frame != frames)) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cerr << "\rdrumseg demo: predicting " << model << ", rotation " << std::setprecision(5) << t << " / " << until
              << ", ETA " << std::fixed << std::setprecision(0)
              << elapsed * static_cast<double>(frames - frame) / static_cast<double>(frame) << " s   " << std::defaultfloat
              << std::flush;
    if (frame == frames) std::cerr << "\n";
  });
}

// 5. The particle-vs-continuum table, as `drumseg compare`.
coupling::CompareTable run_compare(const std::string& run_file, int surrogates) {
  const fields::h5::File run = fields::h5::File::open(run_file, fields::h5::File::Mode::read_only);
  coupling::CompareOptions o;
  o.oscillation.significance.surrogates = surrogates;
  return coupling::compare_run(run, o, [](const std::string& s) { std::cerr << "drumseg demo: comparing, " << s << "\n"; });
}

// The radial segregation the demo shows: small grains' share of the solid volume in the bed's
// core and shell (0.5 each when mixed at equal volumes).
std::string report_radial(const std::string& run_file, const std::string& dir) {
  const fields::h5::File f = fields::h5::File::open(run_file, fields::h5::File::Mode::read_only);
  const auto rot = f.read<double>("/series/rotations");
  const auto core = f.read<double>("/series/core_small");
  const auto shell = f.read<double>("/series/shell_small");
  const auto rsi = f.read<double>("/series/rsi");
  std::printf("\nradial segregation: small grains' share of the solid volume in the core / shell (mixed: 0.50)\n");
  std::printf("  rotation   core    shell   RSI\n");
  std::vector<double> wanted{0.0, 2.0, 5.0};
  for (double r = 10; !rot.empty() && r <= rot.back() + 0.5; r += 10) wanted.push_back(r);
  for (double want : wanted) {
    std::size_t best = 0;
    for (std::size_t k = 0; k < rot.size(); ++k)
      if (std::abs(rot[k] - want) < std::abs(rot[best] - want)) best = k;
    if (rot.empty() || std::abs(rot[best] - want) > 0.5) continue;
    std::printf("  %8.2f  %6.3f  %6.3f  %+6.3f\n", rot[best], core[best], shell[best], rsi[best]);
  }
  write_cross_section(f, dir + "/cross_section.png");
  char line[160];
  std::snprintf(line, sizeof line, "core %.2f / shell %.2f small-grain share at rotation %.3g (mixed: 0.50), RSI %+.3f",
                core.back(), shell.back(), rot.back(), rsi.back());
  return line;
}

std::string mergings(const coupling::Cell& c) {
  return c.available && !c.numbers.empty() ? "mergings at rotations " + c.text : std::string("no merging");
}

const coupling::Cell& cell(const coupling::CompareTable& t, const std::string& prefix, std::size_t column) {
  for (const auto& r : t.rows)
    if (r.quantity.rfind(prefix, 0) == 0) return r.cells.at(column);
  throw std::logic_error("compare table: no row " + prefix);
}

void demo(const DemoOptions& opt) {
  std::filesystem::create_directories(opt.dir);
  step(1, "DEM run of the demo drum into " + opt.dir + "/demo.h5");
  const std::string run = run_dem(opt);
  const std::string radial = report_radial(run, opt.dir);
  step(2, "band-oscillation spectra");
  const fields::Oscillation osc = run_spectrum(run, opt.surrogates);
  step(3, "model selection");
  const std::optional<std::string> chosen = select_models(run);
  // A forecast only from fits that determine their dynamics; the others say why not.
  std::vector<std::string> forecastable;
  std::string no_forecast;
  {
    const fields::h5::File f = fields::h5::File::open(run, fields::h5::File::Mode::read_only);
    for (const std::string& model : coupling::fitted_models(f)) {
      const coupling::FitRecord fit = coupling::read_fit(f, model);
      if (fit.dynamics_determined()) forecastable.push_back(model);
      else if (chosen && model == *chosen) no_forecast = fit.undetermined_reason();
    }
  }
  if (chosen && *chosen == coupling::kFrozen) no_forecast = "no model with dynamics beats the frozen baseline";
  step(4, forecastable.empty() ? "prediction: none, no fit determines its dynamics"
                               : "prediction to rotation " + number(opt.until, "%.6g"));
  for (const std::string& model : forecastable) run_predict(run, model, opt.until);
  step(5, "particle vs continuum");
  const coupling::CompareTable table = run_compare(run, opt.surrogates);
  std::printf("\n%s", table.text().c_str());
  step(6, "report");
  ReportOptions ro;
  ro.run = run;
  ro.output = opt.dir;
  ro.surrogates = opt.surrogates;
  const std::string report = make_report(ro);

  std::printf("\ndrumseg demo: what it found\n");
  std::printf("  radial core: %s\n", radial.c_str());
  const coupling::Cell& birth = cell(table, "band birth", 0);
  const std::string bands = birth.available ? "final count " + cell(table, "final band count", 0).text + "; born at rotation " +
                                                  birth.text + "; " + mergings(cell(table, "merging", 0))
                                            : std::string("none stands out from the counting noise of this short drum's slices");
  std::printf("  bands: %s; oscillation: %s\n", bands.c_str(),
              osc.oscillating ? ("period " + number(osc.period_rotations) + " rotations").c_str() : "no significant line");
  if (chosen && no_forecast.empty()) {
    const auto col = static_cast<std::size_t>(std::find(table.columns.begin(), table.columns.end(), *chosen) - table.columns.begin());
    std::printf("  chosen model: %s (drumseg select: the simplest model the data support); its fit determines:", chosen->c_str());
    const fields::h5::File f = fields::h5::File::open(run, fields::h5::File::Mode::read_only);
    const coupling::FitRecord fit = coupling::read_fit(f, *chosen);
    for (std::size_t i = 0; i < fit.fitted.size(); ++i)
      std::printf(" %s in [%.3g, %.3g]", fit.fitted[i].c_str(), fit.lower[i], fit.upper[i]);
    std::printf("\n");
    if (col < table.columns.size())
      std::printf("  predicted arrest: %s; final band count %s\n", cell(table, "coarsening arrest", col).text.c_str(),
                  cell(table, "final band count", col).text.c_str());
  } else if (chosen) {
    std::printf("  chosen model: %s; it forecasts nothing: %s. This drum and run do not constrain the models' "
                "dynamics.\n", chosen->c_str(), no_forecast.c_str());
  } else {
    std::printf("  chosen model: none (no model was fitted to convergence); no forecast\n");
  }
  std::printf("  report: %s (figures beside it); run file: %s\n", report.c_str(), run.c_str());
}

void add_demo(CLI::App& app) {
  auto opt = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "The whole pipeline on the built-in demo drum: DEM, spectrum, select, predict, compare, report");
  cmd->add_option("-o,--output", opt->dir, "Directory for the run file, the figures and report.md")->capture_default_str();
  cmd->add_option("--set", opt->overrides, "Override a key of the demo scene: section.key=value (repeatable)");
  cmd->add_option("--threads", opt->threads, "OpenMP threads (default: all cores)")->check(CLI::Range(1, 1024));
  cmd->add_option("--until", opt->until, "Last rotation of the prediction")->capture_default_str();
  cmd->add_option("--surrogates", opt->surrogates, "Surrogate fields for the oscillation significance")
      ->check(CLI::Range(19, 100000))
      ->capture_default_str();
  cmd->callback([opt]() {
    stop_on_signals();
    guarded("demo", [&] { demo(*opt); });
  });
}

const CommandRegistration registration{100, add_demo};

}  // namespace

}  // namespace drumseg::apps
