#include "apps/commands.hpp"

#include "fields/synthetic_run.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>

namespace drumseg::apps {

namespace {

struct SyntheticOptions {
  std::string output;
  fields::SyntheticRun run;
  bool stationary = false, concentration = false, no_snapshots = false, overwrite = false;
};

void add_synthetic(CLI::App& app) {
  auto opt = std::make_shared<SyntheticOptions>();
  CLI::App* cmd = app.add_subcommand(
      "synthetic", "Write a synthetic run file with known bands, a merging and (by default) an antiphase oscillation");
  cmd->add_option("-o,--output", opt->output, "Run file to write (HDF5)")->required();
  cmd->add_flag("--stationary", opt->stationary, "No oscillation");
  cmd->add_flag("--concentration", opt->concentration,
                "Continuum layout: /fields/c_small and /fields/core_small instead of grain counts");
  cmd->add_flag("--no-snapshots", opt->no_snapshots, "Write no particle snapshots");
  cmd->add_option("--rotations", opt->run.rotations, "Length of the record (rotations)")->check(CLI::Range(2.0, 1e5));
  cmd->add_option("--period", opt->run.period_rotations, "Oscillation period (rotations)")->check(CLI::PositiveNumber);
  cmd->add_option("--merge", opt->run.merge_rotations, "Rotation at which the middle S-band vanishes")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", opt->run.seed, "Seed of the noise and the grain positions");
  cmd->add_flag("--overwrite", opt->overwrite, "Replace OUTPUT if it exists");
  cmd->callback([opt]() {
    guarded("synthetic", [&] {
      if (std::filesystem::exists(opt->output) && !opt->overwrite)
        throw std::runtime_error(opt->output + ": exists (use --overwrite to replace it)");
      opt->run.oscillating = !opt->stationary;
      opt->run.counts = !opt->concentration;
      if (opt->no_snapshots) opt->run.snapshot_interval = 0;
      fields::write_synthetic_run(opt->output, opt->run);
      std::cerr << "drumseg synthetic: wrote " << opt->output << "\n";
    });
  });
}

const CommandRegistration registration{90, add_synthetic};

}  // namespace

}  // namespace drumseg::apps
