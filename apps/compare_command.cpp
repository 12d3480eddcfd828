#include "apps/commands.hpp"

#include "coupling/compare.hpp"

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>

namespace drumseg::apps {

namespace {

struct CompareOptions {
  std::string run;
  int surrogates = 199;
  bool json = false;
};

void add_compare(CLI::App& app) {
  auto opt = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Particle vs continuum: band birth, mergings, arrest, core loss, final count, period; one column per prediction");
  cmd->add_option("run", opt->run, "Run file (DEM fields, and /predictions from drumseg predict)")->required();
  cmd->add_option("--surrogates", opt->surrogates, "Surrogate fields for the oscillation significance")
      ->check(CLI::Range(19, 100000))
      ->capture_default_str();
  cmd->add_flag("--json", opt->json, "Machine-readable output");
  cmd->callback([opt]() {
    guarded("compare", [&] {
      const fields::h5::File run = fields::h5::File::open(opt->run, fields::h5::File::Mode::read_only);
      coupling::CompareOptions o;
      o.oscillation.significance.surrogates = opt->surrogates;
      const bool tty = isatty(STDERR_FILENO);
      const coupling::CompareTable t = coupling::compare_run(run, o, [tty](const std::string& step) {
        if (tty) std::cerr << "drumseg compare: analysing the " << step << "\n";
      });
      if (t.columns.size() == 1)
        std::cerr << "drumseg compare: " << opt->run << " has no /predictions (run drumseg predict): particle column only\n";
      std::printf("%s", opt->json ? (t.json() + "\n").c_str() : t.text().c_str());
    });
  });
}

const CommandRegistration registration{45, add_compare};

}  // namespace

}  // namespace drumseg::apps
