#include "apps/commands.hpp"

#include "fields/run_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

namespace drumseg::apps {

namespace {

struct AnalyseOptions {
  std::string run;
  double from = -INFINITY, to = INFINITY, origin = NAN;
  int surrogates = 199;
};

// JSON numbers: NaN (none) as null, enough digits to compare runs.
std::string jnum(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string ids(const std::vector<int>& v) {
  std::string s = "[";
  for (std::size_t k = 0; k < v.size(); ++k) s += (k ? ", " : "") + std::to_string(v[k]);
  return s + "]";
}

void tracking_json(std::ostringstream& js, const char* name, const std::optional<fields::Tracking>& t) {
  js << ",\n  \"" << name << "\": ";
  if (!t || t->later.empty()) {
    js << "null";
    return;
  }
  const auto& last = t->later.back();
  js << "{\"origin_rotations\": " << jnum(t->origin_rotations) << ", \"last_rotations\": " << jnum(last.rotations)
     << ", \"origin_bands\": " << t->origin_bands.size() << ", \"last_bands\": " << last.bands.size()
     << ", \"destination\": [";
  for (std::size_t o = 0; o < last.destination.size(); ++o) {
    js << (o ? ", " : "") << "[";
    for (std::size_t b = 0; b < last.destination[o].size(); ++b) js << (b ? ", " : "") << jnum(last.destination[o][b]);
    js << "]";
  }
  js << "]}";
}

// The run's findings, one JSON object: what a campaign's tables and docs/reproduction.md quote.
std::string analysis_json(const fields::RunAnalysis& a) {
  const auto& s = a.segregation;
  const auto& c = a.coarsening;
  const auto& r = a.fields.small.rotations;
  std::ostringstream js;
  const std::size_t n = s.total.size(), tail = std::max<std::size_t>(1, n / 10);
  double final_delta = 0, final_floor = 0;
  for (std::size_t i = n - tail; i < n; ++i) final_delta += s.total[i] / tail, final_floor += a.floor ? a.floor->total[i] / tail : NAN;
  js << "{\n  \"frames\": " << n << ", \"slices\": " << a.fields.small.n_z() << ", \"rotations\": [" << jnum(r.front())
     << ", " << jnum(r.back()) << "],\n"
     << "  \"delta_seg\": {\"first\": " << jnum(s.total.front()) << ", \"last\": " << jnum(s.total.back())
     << ", \"final_mean\": " << jnum(final_delta) << ", \"floor_final_mean\": " << jnum(final_floor)
     << ", \"excess_final\": " << jnum(final_delta - final_floor) << ", \"left_last\": " << jnum(s.left.back())
     << ", \"right_last\": " << jnum(s.right.back()) << ", \"plateau_from\": " << jnum(c.plateau_start_rotations) << "},\n"
     << "  \"bands\": {\"last\": " << c.count.back() << ", \"small_last\": " << c.count_small.back()
     << ", \"large_last\": " << c.count_large.back() << ", \"max\": "
     << (c.count.empty() ? 0 : *std::max_element(c.count.begin(), c.count.end())) << ", \"left_wall\": \"" << c.left_wall
     << "\", \"right_wall\": \"" << c.right_wall << "\", \"left_wall_small_share\": " << jnum(c.left_wall_small_share)
     << ", \"right_wall_small_share\": " << jnum(c.right_wall_small_share)
     << ", \"last_change\": " << jnum(c.last_change_rotations) << ", \"arrest\": " << jnum(c.arrest_rotations)
     << ", \"arrested\": " << (c.arrested ? "true" : "false") << "},\n  \"events\": [";
  for (std::size_t k = 0; k < a.history.events.size(); ++k) {
    const auto& e = a.history.events[k];
    js << (k ? ",\n    " : "\n    ") << "{\"type\": \"" << fields::name(e.type) << "\", \"kind\": \""
       << fields::letter(e.kind) << "\", \"rotations\": " << jnum(e.rotations) << ", \"position\": " << jnum(e.position)
       << ", \"from\": " << ids(e.from) << ", \"to\": " << ids(e.to) << "}";
  }
  js << "],\n  \"core\": ";
  if (a.core) {
    int with_core = 0;
    for (const auto& b : a.core->bands) with_core += b.had_core;
    js << "{\"threshold\": " << jnum(a.core->threshold) << ", \"any\": " << (a.core->any_core ? "true" : "false")
       << ", \"any_whole\": " << (a.core->any_whole ? "true" : "false") << ", \"bands_with_core\": " << with_core << ", \"loss\": " << jnum(a.core->loss_rotations)
       << "}";
  } else {
    js << "null";
  }
  const auto& o = a.oscillation;
  js << ",\n  \"oscillation\": {\"p\": " << jnum(o.significance.p_value) << ", \"oscillating\": "
     << (o.oscillating ? "true" : "false") << ", \"period\": " << jnum(o.period_rotations)
     << ", \"window\": [" << jnum(o.from_rotations) << ", " << jnum(o.to_rotations) << "]}";
  tracking_json(js, "large_tracking", a.tracking);
  tracking_json(js, "small_tracking", a.small_tracking);
  js << "\n}";
  return js.str();
}

void analyse(const AnalyseOptions& opt) {
  const fields::h5::File run = fields::h5::File::open(opt.run, fields::h5::File::Mode::read_only);
  fields::RunAnalysisOptions ao;
  ao.origin_rotations = opt.origin;
  ao.oscillation.from = opt.from;
  ao.oscillation.to = opt.to;
  ao.oscillation.significance.surrogates = opt.surrogates;
  std::printf("%s\n", analysis_json(fields::analyse_run(run, ao)).c_str());
}

void add_analyse(CLI::App& app) {
  auto opt = std::make_shared<AnalyseOptions>();
  CLI::App* cmd = app.add_subcommand(
      "analyse", "Every measure of docs/analysis.md on a run file as one JSON object (read only; no figures)");
  cmd->add_option("run", opt->run, "Run file (HDF5, DEM or continuum)")->required();
  cmd->add_option("--from", opt->from, "First rotation of the spectral window");
  cmd->add_option("--to", opt->to, "Last rotation of the spectral window");
  cmd->add_option("--origin", opt->origin, "Rotation of the snapshot whose bands label the grains' origin");
  cmd->add_option("--surrogates", opt->surrogates, "Surrogate fields for the oscillation's significance")
      ->check(CLI::Range(19, 100000));
  cmd->callback([opt]() { guarded("analyse", [&] { analyse(*opt); }); });
}

const CommandRegistration registration{41, add_analyse};

}  // namespace

}  // namespace drumseg::apps
