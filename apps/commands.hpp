// The subcommands of the drumseg program; each registers itself on the CLI11 app and, when
// it runs, sets the process's exit code.
#pragma once

#include <CLI/CLI.hpp>

namespace drumseg::apps {

void add_run(CLI::App& app);
void add_contacts(CLI::App& app);
void add_demo(CLI::App& app);

void set_exit_code(int code);
int exit_code();

}  // namespace drumseg::apps
