#include "apps/commands.hpp"

#include "dem/ranks.hpp"
#include "dem/run.hpp"

#include <algorithm>
#include <csignal>
#include <iostream>
#include <utility>
#include <vector>

namespace drumseg::apps {

namespace {
int code = 0;

std::vector<std::pair<int, CommandAdder>>& registry() {
  static std::vector<std::pair<int, CommandAdder>> commands;
  return commands;
}

void on_signal(int) { dem::request_stop(); }
}  // namespace

CommandRegistration::CommandRegistration(int order, CommandAdder add) { registry().emplace_back(order, add); }

void add_registered_commands(CLI::App& app) {
  auto commands = registry();
  std::stable_sort(commands.begin(), commands.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [order, add] : commands) add(app);
}

void set_exit_code(int c) { code = c; }
int exit_code() { return code; }

void stop_on_signals() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

void guarded(const char* command, const std::function<void()>& body) {
  try {
    body();
  } catch (const dem::RunError& e) {
    // Every rank of a run meets its RunErrors alike (dem/run.cpp); the writer says it once.
    if (dem::ranks::writer()) std::cerr << "drumseg " << command << ": " << e.what() << "\n";
    set_exit_code(e.exit_code());
  } catch (const std::exception& e) {
    std::cerr << "drumseg " << command << ": " << e.what() << "\n";
    // Another error may be one rank's alone, and the others would wait for it forever.
    if (dem::ranks::size() > 1) dem::ranks::abort(dem::exit_bad_input);
    set_exit_code(dem::exit_bad_input);
  }
}

}  // namespace drumseg::apps
