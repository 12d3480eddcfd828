// drumseg: the command-line program. One subcommand per job (DESIGN.md, "The command line").
#include "apps/commands.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"drumseg: axial segregation of granular mixtures in rotating drums (DEM)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(DRUMSEG_VERSION " (" DRUMSEG_GIT_COMMIT ")"));
  drumseg::apps::add_registered_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return drumseg::apps::exit_code();
}
