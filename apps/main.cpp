// drumseg: the command-line program. One subcommand per job (DESIGN.md, "The command line").
#include "apps/commands.hpp"

#include "dem/ranks.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  // Under an MPI launcher every rank runs the same command (`mpirun -np N drumseg run ...`).
  drumseg::dem::ranks::start(argc, argv);
  CLI::App app{"drumseg: axial segregation of granular mixtures in rotating drums (DEM)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(DRUMSEG_VERSION " (" DRUMSEG_GIT_COMMIT ")"));
  drumseg::apps::add_registered_commands(app);
  int code = 0;
  try {
    app.parse(argc, argv);
    code = drumseg::apps::exit_code();
  } catch (const CLI::ParseError& e) {
    code = drumseg::dem::ranks::writer() ? app.exit(e) : e.get_exit_code();
  }
  drumseg::dem::ranks::finish();
  return code;
}
