#include "apps/commands.hpp"

#include "fields/oscillation.hpp"
#include "fields/run_fields.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

namespace drumseg::apps {

namespace {

struct SpectrumOptions {
  std::string run;
  double from = -INFINITY, to = INFINITY;
  int surrogates = 199;
  bool json = false;
};

void print_findings(const fields::Oscillation& o) {
  std::printf("window: rotations %.4g to %.4g, %zu frames x %zu slices\n", o.from_rotations, o.to_rotations,
              o.spectrum.n_t, o.spectrum.n_z);
  std::printf("strongest line: %.4g per rotation (period %.4g rotations), wavenumber %.4g 1/m, %.3g x background\n",
              o.line.frequency, o.period_rotations, o.line.wavenumber, o.line.ratio);
  std::printf("significance: p = %.4g against %d surrogates (alpha = %.3g): %s\n", o.significance.p_value,
              o.significance.surrogates, o.alpha, o.oscillating ? "oscillating" : "no significant oscillation");
  std::printf("Delta_left / Delta_right: period %.4g rotations, phase left - right %.3f rad\n",
              o.period_partials_rotations, o.phase_left_right_rad);
  for (const auto& [name, k] : {std::pair{"S", &o.small}, std::pair{"L", &o.large}})
    std::printf("%s-bands (%d tracks): position amplitude %.3g mm, width amplitude %.3g mm: %s oscillates\n", name,
                k->tracks, k->position_amplitude * 1e3, k->width_amplitude * 1e3, k->oscillates.c_str());
}

void run_spectrum(const SpectrumOptions& opt) {
  fields::h5::File run = fields::h5::File::open(opt.run, fields::h5::File::Mode::read_write);
  const fields::RunFields f = fields::read_run_fields(run);
  fields::OscillationOptions o;
  o.from = opt.from;
  o.to = opt.to;
  o.significance.surrogates = opt.surrogates;
  const bool tty = isatty(STDERR_FILENO);
  const auto progress = [tty](int done, int total) {
    if (tty && (done % 20 == 0 || done == total)) std::cerr << "\rdrumseg spectrum: surrogate " << done << "/" << total << std::flush;
    if (tty && done == total) std::cerr << "\n";
  };
  const fields::Oscillation result = fields::analyse_oscillation(f.small, o, progress);
  fields::write_spectra(run, result);
  run.close();
  if (opt.json)
    std::printf("%s\n", fields::oscillation_json(result).c_str());
  else
    print_findings(result);
}

void add_spectrum(CLI::App& app) {
  auto opt = std::make_shared<SpectrumOptions>();
  CLI::App* cmd = app.add_subcommand(
      "spectrum", "Band oscillations: 2-D FFT line, its significance, Delta_left/right period and phase; writes /spectra");
  cmd->add_option("run", opt->run, "Run file (HDF5, DEM or continuum)")->required();
  cmd->add_option("--from", opt->from, "First rotation of the window (default: the first frame)");
  cmd->add_option("--to", opt->to, "Last rotation of the window (default: the last frame)");
  cmd->add_option("--surrogates", opt->surrogates, "Surrogate fields for the significance (p resolves 1/(N+1))")
      ->check(CLI::Range(19, 100000));
  cmd->add_flag("--json", opt->json, "Machine-readable output");
  cmd->callback([opt]() { guarded("spectrum", [&] { run_spectrum(*opt); }); });
}

const CommandRegistration registration{40, add_spectrum};

}  // namespace

}  // namespace drumseg::apps
