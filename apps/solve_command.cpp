#include "apps/commands.hpp"

#include "continuum/solve.hpp"
#include "dem/run.hpp"

#include <unistd.h>

#include <iostream>
#include <memory>

namespace drumseg::apps {

namespace {

void print_json(const continuum::SolveSummary& s, const std::string& output) {
  const continuum::Statistics& st = s.statistics;
  std::cout.precision(17);
  std::cout << "{\"model\": \"" << s.model << "\", \"method\": \"" << s.method << "\", \"output\": \"" << output
            << "\", \"cells\": " << s.cells << ", \"frames\": " << s.frames << ", \"mass_drift\": " << s.mass_drift
            << ", \"steps\": " << st.steps << ", \"rhs_evaluations\": " << st.rhs_evaluations
            << ", \"jacobian_evaluations\": " << st.jacobian_evaluations << ", \"wall_seconds\": " << s.wall_seconds
            << ", \"band_count_final\": " << s.band_count_final << ", \"delta_seg_final\": " << s.delta_seg_final;
  if (s.method == "explicit") std::cout << ", \"dt\": " << st.dt << ", \"dt_limit\": " << st.explicit_dt_limit;
  std::cout << "}\n";
}

void add_solve(CLI::App& app) {
  auto opt = std::make_shared<continuum::SolveOptions>();
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("solve", "Integrate a continuum model file and write a run file");
  cmd->add_option("model", opt->model_path, "Model file (TOML, see examples/continuum/ and docs/models.md)")
      ->required();
  cmd->add_option("-o,--output", opt->output, "Run file to write (HDF5)")->required();
  cmd->add_option("--set", opt->overrides, "Override a key: name=value or section.key=value (repeatable)");
  cmd->add_flag("--overwrite", opt->overwrite, "Replace OUTPUT if it exists");
  cmd->add_flag("--json", *json, "Print the summary as JSON on stdout");
  cmd->callback([opt, json]() {
    opt->progress_on_terminal = isatty(STDERR_FILENO);
    guarded("solve", [&] {
      try {
        const continuum::SolveSummary s = continuum::solve_model_file(*opt, std::cerr);
        if (*json) print_json(s, opt->output);
        else
          std::cerr << "drumseg solve: " << s.model << " with " << s.method << ", " << s.cells << " cells, "
                    << s.statistics.steps << " steps, " << s.statistics.rhs_evaluations << " right-hand sides in "
                    << s.wall_seconds << " s; " << s.band_count_final << " bands; mass drift " << s.mass_drift
                    << "; wrote " << opt->output << "\n";
      } catch (const continuum::SolveError& e) {
        throw dem::RunError(e.what(), e.exit_code());
      }
    });
  });
}

const CommandRegistration registration{15, add_solve};

}  // namespace

}  // namespace drumseg::apps
