#include "apps/commands.hpp"

#include "apps/figures.hpp"
#include "apps/report_figures.hpp"
#include "apps/report_text.hpp"
#include "fields/xdmf.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

namespace drumseg::apps {

namespace {

struct ReportOptions {
  std::string run, output;
  double origin = std::numeric_limits<double>::quiet_NaN();
  double from = -INFINITY, to = INFINITY;
};

using Plot = void (*)(const fields::RunAnalysis&, const std::string&);

void make_report(const ReportOptions& opt) {
  namespace fs = std::filesystem;
  const fields::h5::File run = fields::h5::File::open(opt.run, fields::h5::File::Mode::read_only);
  fields::RunAnalysisOptions ao;
  ao.origin_rotations = opt.origin;
  ao.oscillation.from = opt.from;
  ao.oscillation.to = opt.to;
  const bool tty = isatty(STDERR_FILENO);
  std::cerr << "drumseg report: analysing " << opt.run << "\n";
  const fields::RunAnalysis a = fields::analyse_run(run, ao, [tty](int done, int total) {
    if (tty && (done % 20 == 0 || done == total)) std::cerr << "\rdrumseg report: surrogate " << done << "/" << total << std::flush;
    if (tty && done == total) std::cerr << "\n";
  });
  fs::create_directories(opt.output);
  const bool snaps = !a.snapshots.empty();
  const std::string no_snaps = "the run file has no /snapshots (a continuum run, or none written).";
  struct Entry {
    std::string file, title;
    Plot plot;
    bool possible;
    std::string why_not;
  };
  const std::vector<Entry> entries = {
      {"spacetime_binary.png", "Binary space-time plot (paper fig. 1a)", plot_binary_space_time, true, ""},
      {"spacetime_grey.png", "Grey space-time plot of c_s(z, t) (paper fig. 3)", plot_grey_space_time, true, ""},
      {"segregation.png", "Delta_seg and the partial functions (paper figs. 2, 4)", plot_segregation, true, ""},
      {"power_spectrum.png", "2-D power spectrum with its strongest line", plot_power_spectrum, true, ""},
      {"partial_spectra.png", "Spectra of Delta_left and Delta_right", plot_partial_spectra, true, ""},
      {"band_count.png", "Band count N(t) and coarsening arrest", plot_band_count, true, ""},
      {"core_fraction.png", "Radial core: small-grain fraction in each L-band's core", plot_core_fraction,
       a.core.has_value(), "the run file has no core field (/fields/core_small or core counts)."},
      {"drum_snapshot.png", "The drum at the last snapshot (paper fig. 1b)", plot_drum_snapshot, snaps, no_snaps},
      {"large_by_origin.png", "Large grains coloured by origin band (paper fig. 5a)", plot_large_by_origin,
       a.tracking.has_value(), snaps ? "no L-band at the origin snapshot." : no_snaps},
  };
  std::vector<Figure> figures;
  for (const Entry& e : entries) {
    if (e.possible) {
      std::cerr << "drumseg report: " << e.file << "\n";
      e.plot(a, (fs::path(opt.output) / e.file).string());
    }
    figures.push_back({e.file, e.title, e.possible, e.why_not});
  }
  if (snaps) {
    write_cross_section(run, (fs::path(opt.output) / "cross_section.png").string());
    figures.push_back({"cross_section.png", "Cross-section at z = l/2, last snapshot", true, ""});
  }
  const std::string xdmf = fs::path(opt.run).stem().string() + ".xmf";
  const fs::path reference = fs::relative(fs::absolute(opt.run), fs::absolute(opt.output));
  fields::write_xdmf(run, reference.string(), (fs::path(opt.output) / xdmf).string());
  std::ofstream md(fs::path(opt.output) / "report.md");
  md << report_markdown(opt.run, a, figures, xdmf);
  if (!md) throw std::runtime_error(opt.output + "/report.md: cannot write");
  std::cerr << "drumseg report: wrote " << figures.size() << " sections to " << opt.output << "/report.md\n";
}

void add_report(CLI::App& app) {
  auto opt = std::make_shared<ReportOptions>();
  CLI::App* cmd = app.add_subcommand("report", "PNG figures of every analysis, report.md and an XDMF sidecar for ParaView");
  cmd->add_option("run", opt->run, "Run file (HDF5, DEM or continuum); read only")->required();
  cmd->add_option("-o,--output", opt->output, "Folder for the figures, report.md and RUN.xmf")->required();
  cmd->add_option("--origin", opt->origin,
                  "Rotation of the snapshot whose L-bands label the large grains (default: earliest with most L-bands)");
  cmd->add_option("--from", opt->from, "First rotation of the spectral window");
  cmd->add_option("--to", opt->to, "Last rotation of the spectral window");
  cmd->callback([opt]() { guarded("report", [&] { make_report(*opt); }); });
}

const CommandRegistration registration{50, add_report};

}  // namespace

}  // namespace drumseg::apps
