#include "apps/commands.hpp"

#include "apps/figures.hpp"
#include "apps/report.hpp"
#include "apps/report_figures.hpp"
#include "apps/report_text.hpp"
#include "coupling/compare.hpp"
#include "coupling/predict.hpp"
#include "coupling/select.hpp"
#include "fields/xdmf.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

namespace drumseg::apps {

namespace {

using Plot = void (*)(const fields::RunAnalysis&, const std::string&);

coupling::LawFit law_of(const fields::h5::File& run, const std::string& g) {
  coupling::LawFit law;
  law.kind = coupling::law_kind(run.attr_string(g, "law"));
  law.a = run.attr_double(g, "law_a");
  law.b = run.attr_double(g, "law_b");
  law.rms = run.attr_double(g, "law_rms");
  law.r_squared = run.attr_double(g, "law_r_squared");
  return law;
}

// The fit, ranking, prediction and comparison sections, with their figures.
std::string coupling_sections(const fields::h5::File& run, const fields::RunAnalysis& a, const ReportOptions& opt) {
  namespace fs = std::filesystem;
  std::vector<FitSection> fits;
  for (const std::string& model : coupling::fitted_models(run)) {
    FitSection s{coupling::read_fit(run, model), {"fit_" + model + ".png", "Fit of " + model + ": DEM, model, residual", true, ""}};
    const auto& f = s.fit;
    const std::size_t cells = static_cast<std::size_t>(f.cells) * f.rotations.size();
    if (f.rotations.size() < 2 || f.observed.size() != cells || f.fitted_field.size() != cells || f.residual.size() != cells) {
      s.figure.drawn = false;
      s.figure.why_not = "the fit record lacks the observed, fitted or residual field over two frames or more.";
    } else {
      std::cerr << "drumseg report: " << s.figure.file << "\n";
      plot_fit(f, (fs::path(opt.output) / s.figure.file).string());
    }
    fits.push_back(std::move(s));
  }
  std::vector<PredictedCount> predictions;
  for (const std::string& model : coupling::predicted_models(run)) {
    const std::string g = "/predictions/" + model;
    PredictedCount p;
    p.model = model;
    p.rotations = run.read<double>(g + "/rotations");
    const auto n = run.read<std::int32_t>(g + "/band_count");
    p.count.assign(n.begin(), n.end());
    p.law = law_of(run, g);
    p.arrested = run.attr_int(g, "arrested") != 0;
    p.arrest_rotations = run.attr_double(g, "arrest_rotations");
    p.forecast = !run.has_attr(g, "forecast") || run.attr_int(g, "forecast") != 0;
    if (run.exists(g + "/band")) {
      p.band_rotations = run.read<double>(g + "/band/rotations");
      p.band_low = run.read<double>(g + "/band/count_low");
      p.band_high = run.read<double>(g + "/band/count_high");
      p.band_level = run.attr_double(g + "/band", "level");
    }
    predictions.push_back(std::move(p));
  }
  Figure prediction_figure{"prediction.png", "Predicted band count N(t) and coarsening law", !predictions.empty(), ""};
  std::optional<coupling::CompareTable> table;
  if (!predictions.empty()) {
    std::cerr << "drumseg report: prediction.png\n";
    plot_prediction(a, predictions, (fs::path(opt.output) / prediction_figure.file).string());
    // The table as `drumseg compare` gives it: whole fields (the spectral window of --from and
    // --to is the DEM's; the prediction starts where the DEM ends).
    coupling::CompareOptions co;
    co.oscillation.significance.surrogates = opt.surrogates;
    table = coupling::compare_run(run, co, [](const std::string& step) {
      std::cerr << "drumseg report: comparing, " << step << "\n";
    });
  }
  const Choice choice{coupling::chosen_model(run),
                      run.exists("/fits") && run.has_attr("/fits", "chosen_reason") ? run.attr_string("/fits", "chosen_reason") : ""};
  return coupling_markdown(fits, choice, predictions, prediction_figure, table);
}

}  // namespace

std::string make_report(const ReportOptions& opt) {
  namespace fs = std::filesystem;
  const fields::h5::File run = fields::h5::File::open(opt.run, fields::h5::File::Mode::read_only);
  fields::RunAnalysisOptions ao;
  ao.origin_rotations = opt.origin;
  ao.oscillation.from = opt.from;
  ao.oscillation.to = opt.to;
  ao.oscillation.significance.surrogates = opt.surrogates;
  const bool tty = isatty(STDERR_FILENO);
  std::cerr << "drumseg report: analysing " << opt.run << "\n";
  const fields::RunAnalysis a = fields::analyse_run(run, ao, [tty](int done, int total) {
    if (tty && (done % 20 == 0 || done == total)) std::cerr << "\rdrumseg report: surrogate " << done << "/" << total << std::flush;
    if (tty && done == total) std::cerr << "\n";
  });
  fs::create_directories(opt.output);
  const bool snaps = !a.snapshots.empty();
  const std::string no_snaps = "the run file has no /snapshots (a continuum run, or none written).";
  // A compact copy may keep only z: the figures drawn across the drum need x (and y for depth).
  const bool across = snaps && !a.snapshots.back().x.empty() && !a.snapshots.back().y.empty();
  const std::string no_across = "its snapshots keep only the axial position (a compact copy).";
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
      {"drum_snapshot.png", "The drum at the last snapshot (paper fig. 1b)", plot_drum_snapshot, across,
       snaps ? no_across : no_snaps},
      {"large_by_origin.png", "Large grains coloured by origin band (paper fig. 5a)", plot_large_by_origin,
       a.tracking.has_value() && across,
       !snaps ? no_snaps : !across ? no_across : "no L-band at the origin snapshot."},
  };
  std::vector<Figure> figures;
  for (const Entry& e : entries) {
    if (e.possible) {
      std::cerr << "drumseg report: " << e.file << "\n";
      e.plot(a, (fs::path(opt.output) / e.file).string());
    }
    figures.push_back({e.file, e.title, e.possible, e.why_not});
  }
  if (across) {
    write_cross_section(run, (fs::path(opt.output) / "cross_section.png").string());
    figures.push_back({"cross_section.png", "Cross-section at z = l/2, last snapshot", true, ""});
  }
  const std::string xdmf = fs::path(opt.run).stem().string() + ".xmf";
  const fs::path reference = fs::relative(fs::absolute(opt.run), fs::absolute(opt.output));
  fields::write_xdmf(run, reference.string(), (fs::path(opt.output) / xdmf).string());
  const std::string coupling = coupling_sections(run, a, opt);
  const fs::path report = fs::path(opt.output) / "report.md";
  std::ofstream md(report);
  md << report_markdown(opt.run, a, figures, xdmf, coupling);
  if (!md) throw std::runtime_error(opt.output + "/report.md: cannot write");
  std::cerr << "drumseg report: wrote " << report.string() << "\n";
  return report.string();
}

namespace {

void add_report(CLI::App& app) {
  auto opt = std::make_shared<ReportOptions>();
  CLI::App* cmd = app.add_subcommand("report", "PNG figures of every analysis, report.md and an XDMF sidecar for ParaView");
  cmd->add_option("run", opt->run, "Run file (HDF5, DEM or continuum); read only")->required();
  cmd->add_option("-o,--output", opt->output, "Folder for the figures, report.md and RUN.xmf")->required();
  cmd->add_option("--origin", opt->origin,
                  "Rotation of the snapshot whose L-bands label the large grains (default: earliest with most L-bands)");
  cmd->add_option("--from", opt->from, "First rotation of the spectral window");
  cmd->add_option("--to", opt->to, "Last rotation of the spectral window");
  cmd->add_option("--surrogates", opt->surrogates, "Surrogate fields for the oscillation significance")
      ->check(CLI::Range(19, 100000))
      ->capture_default_str();
  cmd->callback([opt]() { guarded("report", [&] { make_report(*opt); }); });
}

const CommandRegistration registration{50, add_report};

}  // namespace

}  // namespace drumseg::apps
