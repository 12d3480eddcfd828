#include "apps/commands.hpp"

#include "coupling/predict.hpp"
#include "dem/run.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>

namespace drumseg::apps {

namespace {

void print_prediction(const coupling::Prediction& p, bool json) {
  const auto& c = p.coarsening;
  const int final_count = p.band_count.empty() ? 0 : p.band_count.back();
  if (json) {
    std::printf(
        "{\"model\": \"%s\", \"start_rotations\": %.10g, \"until_rotations\": %.10g, \"frames\": %zu, "
        "\"final_band_count\": %d, \"law\": \"%s\", \"law_formula\": \"%s\", \"law_a\": %.10g, \"law_b\": %.10g, "
        "\"law_rms\": %.10g, \"law_r_squared\": %.10g, \"arrested\": %s, \"arrest_rotations\": %.10g, "
        "\"last_change_rotations\": %s, \"steps\": %ld, \"wall_seconds\": %.4g, \"forecast\": %s, \"caveat\": \"%s\"}\n",
        p.model.c_str(), p.start_rotations, p.until_rotations, p.fields.small.n_t(), final_count,
        coupling::law_name(p.law.kind), p.law.formula().c_str(), p.law.a, p.law.b, p.law.rms, p.law.r_squared,
        c.arrested ? "true" : "false", c.arrest_rotations,
        std::isnan(c.last_change_rotations) ? "null" : std::to_string(c.last_change_rotations).c_str(),
        p.statistics.steps, p.wall_seconds, p.forecast ? "true" : "false", p.caveat.c_str());
    return;
  }
  if (!p.forecast) std::printf("NOT A FORECAST (--force): %s; what follows integrates the model at those values\n", p.caveat.c_str());
  std::printf("prediction of %s: rotations %.6g to %.6g, %zu frames, written to /predictions/%s\n", p.model.c_str(),
              p.start_rotations, p.until_rotations, p.fields.small.n_t(), p.model.c_str());
  std::printf("band count: %d at the start, %d at rotation %.6g\n", p.band_count.front(), final_count, p.until_rotations);
  std::printf("coarsening law: %s (%s, rms %.3g bands, R^2 %.3f, t in rotations)\n", p.law.formula().c_str(),
              coupling::law_name(p.law.kind), p.law.rms, p.law.r_squared);
  if (c.arrested)
    std::printf("predicted arrest: rotation %.4g (neither N nor Delta_seg changes after it)\n", c.arrest_rotations);
  else
    std::printf("predicted arrest: none by rotation %.6g (last change of N at %.4g)\n", p.until_rotations,
                c.last_change_rotations);
  std::printf("CVODE: %ld steps in %.2f s\n", p.statistics.steps, p.wall_seconds);
}

std::string rotation_text(double r) {
  if (std::isinf(r)) return "beyond the horizon";
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", r);
  return b;
}

std::string json_rotation(double r) { return std::isfinite(r) ? std::to_string(r) : "null"; }

// The band and one run against it: the fitted run (`against` empty) or another run of the scene.
void print_band(const coupling::PredictionBand& b, const coupling::BandCoverage& c, bool json, const std::string& against) {
  const double pct = 100 * b.level;
  if (json) {
    std::printf(
        "{\"%s\": {%s%s%s\"level\": %.4g, \"draws\": %d, \"failed\": %d, \"redrawn\": %d, \"after_rotations\": %.10g, "
        "\"merging_low\": %s, \"merging_median\": %s, \"merging_high\": %s, \"merging_fraction\": %.4g, "
        "\"left_fraction\": %s, \"run_frames_after\": %zu, \"count_inside\": %zu, \"delta_seg_inside\": %zu, "
        "\"run_merging_rotations\": %s, \"run_merging_position\": %s, \"merging_covered\": %s, \"side_agrees\": %s}}\n",
        against.empty() ? "band" : "against", against.empty() ? "" : "\"run\": \"", against.c_str(),
        against.empty() ? "" : "\", ", b.level, b.draws, b.failed, b.redrawn, b.after_rotations, json_rotation(b.merging_low).c_str(),
        json_rotation(b.merging_median).c_str(), json_rotation(b.merging_high).c_str(), b.merging_fraction,
        json_rotation(b.left_fraction).c_str(), c.frames, c.count_inside, c.delta_inside,
        json_rotation(c.merging.rotations).c_str(), json_rotation(c.merging.position).c_str(),
        c.merging_covered ? "true" : "false", c.side_agrees ? "true" : "false");
    return;
  }
  if (!against.empty()) {
    std::printf("%s against the band: N inside in %zu of %zu frames after rotation %.4g, Delta_seg in %zu; first merging ",
                against.c_str(), c.count_inside, c.frames, b.after_rotations, c.delta_inside);
    if (std::isnan(c.merging.rotations)) std::printf("none by its end, %s\n", c.merging_covered ? "covered" : "not covered");
    else
      std::printf("at rotation %.4g, z = %.3g m: %s%s\n", c.merging.rotations, c.merging.position,
                  c.merging_covered ? "covered" : "not covered",
                  b.merging_fraction == 0 ? "" : c.side_agrees ? ", on the side most draws give" : ", not on the side most draws give");
    return;
  }
  std::printf("prediction band (%.0f %%, %d draws of the fit's parameters and start state with the run's counting noise; %d failed, %d redrawn):\n",
              pct, b.draws, b.failed, b.redrawn);
  if (b.merging_fraction == 0)
    std::printf("  first merging after rotation %.4g: none in any draw by rotation %.6g\n", b.after_rotations,
                b.rotations.back());
  else
    std::printf("  first merging after rotation %.4g: %s to %s (median %s); %.0f %% of the draws merge by rotation %.6g, "
                "%.0f %% of those on the left\n",
                b.after_rotations, rotation_text(b.merging_low).c_str(), rotation_text(b.merging_high).c_str(),
                rotation_text(b.merging_median).c_str(), 100 * b.merging_fraction, b.rotations.back(), 100 * b.left_fraction);
  if (c.frames == 0) {
    std::printf("  the run has no frames after the fit's data to check the band against\n");
    return;
  }
  std::printf("  the run after rotation %.4g: N inside the band in %zu of %zu frames, Delta_seg in %zu\n", b.after_rotations,
              c.count_inside, c.frames, c.delta_inside);
  if (std::isnan(c.merging.rotations))
    std::printf("  the run's first merging after it: none by its end; %s\n", c.merging_covered ? "covered" : "not covered");
  else
    std::printf("  the run's first merging after it: rotation %.4g at z = %.3g m; %s%s\n", c.merging.rotations,
                c.merging.position, c.merging_covered ? "covered" : "not covered",
                b.merging_fraction == 0 ? "" : c.side_agrees ? ", on the side most draws give" : ", not on the side most draws give");
}

void add_predict(CLI::App& app) {
  auto opt = std::make_shared<coupling::PredictRunOptions>();
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "predict", "Long-time coarsening from a fit: integrates /fits/MODEL to --until, writes /predictions/MODEL");
  cmd->add_option("run", opt->run, "Run file with a fit (drumseg fit or select)")->required();
  cmd->add_option("--model", opt->model, "The fitted model to predict with")->required();
  cmd->add_option("--until", opt->until, "Last rotation of the prediction (after the data's end)")->capture_default_str();
  cmd->add_option("--uniform-frames", opt->uniform_frames, "Frames at the data's spacing after the fit's end")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--geometric-frames", opt->geometric_frames, "Frames spaced geometrically from there to --until")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_flag("--force", opt->force,
                "Integrate a fit whose dynamics are not determined (or that did not converge), labelled not a forecast");
  cmd->add_option("--draws", opt->band.draws,
                 "Prediction band: draws of the fit's parameters and start state, each with the run's counting noise (0: none)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_option("--level", opt->band.level, "The prediction band's central fraction of the draws")
      ->check(CLI::Range(0.5, 0.999))
      ->capture_default_str();
  cmd->add_option("--seed", opt->band.seed, "Seed of the band's draws and noise")->capture_default_str();
  cmd->add_option("--against", opt->against,
                  "Other runs of the scene (other seeds, the same frames) whose N, Delta_seg and first merging are checked against the band");
  cmd->add_flag("--json", *json, "Machine-readable output");
  cmd->callback([opt, json]() {
    guarded("predict", [&] {
      const bool tty = isatty(STDERR_FILENO);
      const auto start = std::chrono::steady_clock::now();
      std::size_t shown = 0;
      const auto progress = [&](std::size_t frame, std::size_t frames, double t) {
        if (!tty || (frame != frames && frame < shown + frames / 50)) return;
        shown = frame;
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double eta = elapsed * static_cast<double>(frames - frame) / static_cast<double>(frame);
        std::cerr << "\rdrumseg predict: rotation " << std::setprecision(5) << t << " / " << opt->until << " (frame "
                  << frame << "/" << frames << "), ETA " << std::fixed << std::setprecision(0) << eta << " s   "
                  << std::defaultfloat << std::flush;
        if (frame == frames) std::cerr << "\n";
      };
      try {
        const coupling::Prediction p = coupling::predict_run(*opt, progress);
        print_prediction(p, *json);
        if (p.band) print_band(*p.band, *p.coverage, *json, "");
        for (const auto& [file, coverage] : p.against) print_band(*p.band, coverage, *json, file);
      } catch (const continuum::SolveError& e) {
        throw dem::RunError(e.what(), e.exit_code());
      }
    });
  });
}

const CommandRegistration registration{44, add_predict};

}  // namespace

}  // namespace drumseg::apps
