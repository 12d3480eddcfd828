// The subcommands of the drumseg program. Each lives in its own apps/*_command.cpp and
// registers itself with one line, `const CommandRegistration reg{order, add_x};`, so a new
// subcommand is one new file (`order` sorts the --help listing).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace drumseg::apps {

using CommandAdder = void (*)(CLI::App&);
struct CommandRegistration {
  CommandRegistration(int order, CommandAdder add);
};
void add_registered_commands(CLI::App& app);

void set_exit_code(int code);
int exit_code();

// Ctrl-C and SIGTERM ask a running DEM run to checkpoint and stop.
void stop_on_signals();
// Runs a subcommand's body; an error becomes one line on stderr and the exit code.
void guarded(const char* command, const std::function<void()>& body);

}  // namespace drumseg::apps
