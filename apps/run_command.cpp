#include "apps/commands.hpp"

#include "dem/ranks.hpp"
#include "dem/run.hpp"

#include <unistd.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <string>

namespace drumseg::apps {

namespace {

void add_run(CLI::App& app) {
  auto opt = std::make_shared<dem::RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Run the DEM drum of a scene file and write a run file");
  cmd->add_option("scene", opt->scene_path, "Scene file (TOML, see examples/README.md)")->required();
  cmd->add_option("-o,--output", opt->output, "Run file to write (HDF5); its checkpoint is OUTPUT.ckpt")->required();
  cmd->add_option("--set", opt->overrides, "Override a scene key: section.key=value (repeatable)");
  cmd->add_option("--threads", opt->threads, "OpenMP threads (default: all cores); results do not depend on it")
      ->check(CLI::Range(1, 1024));
  cmd->add_option_function<std::string>(
         "--backend",
         [opt](const std::string& name) {
           using Kind = dem::EngineConfig::BackendKind;
           opt->backend = name == "serial" ? Kind::serial : (name == "slab" ? Kind::slab : Kind::cpu);
         },
         "Engine backend: cpu (threads and SIMD, the default), serial (the plain reference loops on one thread) or "
         "slab (the drum cut along its axis over MPI ranks: what a run started by mpirun on several ranks uses); "
         "results do not depend on it")
      ->check(CLI::IsMember({"cpu", "serial", "slab"}));
  cmd->add_flag("--resume", opt->resume,
                "Continue OUTPUT from its last checkpoint (time.rotations may be raised)");
  cmd->add_flag("--overwrite", opt->overwrite, "Replace OUTPUT if it exists (a new run never does so silently)");
  cmd->callback([opt]() {
    opt->progress_on_terminal = isatty(STDERR_FILENO);
    stop_on_signals();
    guarded("run", [&] {
      const dem::RunSummary s = dem::run(*opt, std::cerr);
      if (!dem::ranks::writer()) return;
      std::cerr << "drumseg run: neighbour list " << s.pairs_per_grain << " pairs per grain, rebuilt every "
                << s.steps_per_rebuild << " steps (" << std::lround(100 * s.rebuild_share) << " % of the time); "
                << s.contacts_per_grain << " contacts per grain\n";
      std::cerr << "drumseg run: " << s.grains << " grains, " << s.steps << " steps in " << s.wall_seconds
                << " s: " << s.particle_steps_per_second << " p-steps/s; wrote " << opt->output << "\n";
    });
  });
}

const CommandRegistration registration{10, add_run};

}  // namespace

}  // namespace drumseg::apps
