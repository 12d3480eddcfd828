#include "apps/commands.hpp"

#include "demo_scene.hpp"
#include "apps/figures.hpp"
#include "dem/run.hpp"
#include "fields/h5.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace drumseg::apps {

namespace {

struct DemoOptions {
  std::string dir = "demo-output";
  std::vector<std::string> overrides;
  int threads = 0;
};

// The radial segregation the demo shows: small grains' share of the solid volume in the bed's
// core and shell (0.5 each when mixed at equal volumes).
void report_radial(const std::string& run_file, const std::string& dir) {
  const fields::h5::File f = fields::h5::File::open(run_file, fields::h5::File::Mode::read_only);
  const auto rot = f.read<double>("/series/rotations");
  const auto core = f.read<double>("/series/core_small");
  const auto shell = f.read<double>("/series/shell_small");
  const auto rsi = f.read<double>("/series/rsi");
  std::printf("\nradial segregation: small grains' share of the solid volume in the core / shell (mixed: 0.50)\n");
  std::printf("  rotation   core    shell   RSI\n");
  for (double want : {0.0, 2.0, 5.0, 10.0}) {
    std::size_t best = 0;
    for (std::size_t k = 0; k < rot.size(); ++k)
      if (std::abs(rot[k] - want) < std::abs(rot[best] - want)) best = k;
    if (rot.empty() || std::abs(rot[best] - want) > 0.5) continue;
    std::printf("  %8.2f  %6.3f  %6.3f  %+6.3f\n", rot[best], core[best], shell[best], rsi[best]);
  }
  const std::string png = dir + "/cross_section.png";
  write_cross_section(f, png);
  std::printf("\ncross-section of the last snapshot: %s\n", png.c_str());
}

}  // namespace

namespace {

void add_demo(CLI::App& app) {
  auto opt = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand("demo", "Run the built-in demo drum and report what it shows");
  cmd->add_option("-o,--output", opt->dir, "Directory for the run file and the figures")->capture_default_str();
  cmd->add_option("--set", opt->overrides, "Override a key of the demo scene: section.key=value (repeatable)");
  cmd->add_option("--threads", opt->threads, "OpenMP threads (default: all cores)")->check(CLI::Range(1, 1024));
  cmd->callback([opt]() {
    stop_on_signals();
    guarded("demo", [&] {
      std::filesystem::create_directories(opt->dir);
      dem::RunOptions ro;
      ro.scene_path = "demo scene (examples/demo.toml)";
      ro.scene_text = demo_scene_toml;
      ro.overrides = opt->overrides;
      ro.output = opt->dir + "/demo.h5";
      ro.threads = opt->threads;
      ro.overwrite = true;  // the demo's directory is its own
      ro.progress_on_terminal = isatty(STDERR_FILENO);
      std::cerr << "drumseg demo: running the demo drum into " << ro.output << "\n";
      const dem::RunSummary s = dem::run(ro, std::cerr);
      std::printf("drumseg demo: %lld grains, %.2f rotations, %.3g p-steps/s\n", static_cast<long long>(s.grains),
                  s.rotations, s.particle_steps_per_second);
      report_radial(ro.output, opt->dir);
      std::printf("run file: %s (open with h5py or h5dump)\n", ro.output.c_str());
    });
  });
}

const CommandRegistration registration{100, add_demo};

}  // namespace

}  // namespace drumseg::apps
