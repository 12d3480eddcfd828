#include "apps/commands.hpp"
#include "apps/run_group.hpp"

#include "fields/run_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace drumseg::apps {

namespace {

struct AnalyseOptions {
  std::vector<std::string> runs;
  bool table = false;
  double from = -INFINITY, to = INFINITY, origin = NAN;
  bool before_merging = false;
  int surrogates = 199;
};

// Means over the last tenth of the frames (as coarsening's plateau takes its final value): Delta_seg
// and, on DEM counts, its random-mixture floor (NaN without one).
std::pair<double, double> final_means(const fields::RunAnalysis& a) {
  const auto& s = a.segregation.total;
  const std::size_t n = s.size(), tail = std::max<std::size_t>(1, n / 10);
  double delta = 0, floor = 0;
  for (std::size_t i = n - tail; i < n; ++i) delta += s[i] / tail, floor += a.floor ? a.floor->total[i] / tail : 0;
  return {delta, a.floor ? floor : NAN};
}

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
  const std::size_t n = s.total.size();
  const auto [final_delta, final_floor] = final_means(a);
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
       << ", \"strongest_minimum\": " << jnum(a.core->strongest_minimum) << "}";
  } else {
    js << "null";
  }
  const auto& o = a.oscillation;
  js << ",\n  \"oscillation\": {\"p\": " << jnum(o.significance.p_value) << ", \"oscillating\": "
     << (o.oscillating ? "true" : "false") << ", \"period\": " << jnum(o.period_rotations)
     << ", \"window\": [" << jnum(o.from_rotations) << ", " << jnum(o.to_rotations) << "], \"window_rule\": \""
     << a.window_rule << "\", \"band\": [" << jnum(o.band_from) << ", " << jnum(o.band_to)
     << "], \"band_rms_left\": " << jnum(o.band_rms_left) << ", \"band_rms_right\": " << jnum(o.band_rms_right) << "}";
  tracking_json(js, "large_tracking", a.tracking);
  tracking_json(js, "small_tracking", a.small_tracking);
  js << "\n}";
  return js.str();
}

// One table row's numbers of a run.
struct Row {
  std::string name, group;
  double rotations = 0, delta = 0, floor = NAN, bands = 0, small = 0, large = 0, last_change = NAN, loss = NAN;
  double p = NAN, period = NAN, window_from = NAN, window_to = NAN, band_rms = NAN, kept = NAN;  // kept: the least, over origin L-bands, of the most of it one band holds
  double events = 0, events_per_rotation = 0;  // band births, deaths, mergings and splittings
  char left = '?', right = '?';
  bool arrested = false, oscillating = false, any_core = false, any_whole = false;
};

Row row_of(const std::string& path, const fields::RunAnalysis& a) {
  Row r;
  const RunName n = run_name(path);
  r.name = n.name;
  r.group = n.group;
  std::tie(r.delta, r.floor) = final_means(a);
  r.rotations = a.fields.small.rotations.back();
  r.events = static_cast<double>(a.history.events.size());
  const double span = r.rotations - a.fields.small.rotations.front();
  r.events_per_rotation = span > 0 ? r.events / span : NAN;
  const auto& c = a.coarsening;
  r.bands = c.count.back();
  r.small = c.count_small.back();
  r.large = c.count_large.back();
  r.left = c.left_wall;
  r.right = c.right_wall;
  r.last_change = c.last_change_rotations;
  r.arrested = c.arrested;
  if (a.core) r.any_core = a.core->any_core, r.any_whole = a.core->any_whole, r.loss = a.core->loss_rotations;
  r.p = a.oscillation.significance.p_value;
  r.period = a.oscillation.period_rotations;
  r.window_from = a.oscillation.from_rotations;
  r.window_to = a.oscillation.to_rotations;
  r.band_rms = 0.5 * (a.oscillation.band_rms_left + a.oscillation.band_rms_right);
  r.oscillating = a.oscillation.oscillating;
  if (a.tracking && !a.tracking->later.empty()) {
    r.kept = 1;
    for (const auto& d : a.tracking->later.back().destination)
      if (!d.empty()) r.kept = std::min(r.kept, *std::max_element(d.begin(), d.end()));
  }
  return r;
}

std::string fmt(double v, const char* f = "%.3g") {
  if (!std::isfinite(v)) return "-";
  char buf[40];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Mean +- s.d. over a group's runs (the s.d. of the runs, n - 1; one run: its value alone).
std::string spread(const std::vector<double>& v) {
  double m = 0, q = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) m += x, ++n;
  if (n == 0) return "-";
  m /= n;
  for (double x : v)
    if (std::isfinite(x)) q += (x - m) * (x - m);
  return n == 1 ? fmt(m) : fmt(m) + " +- " + fmt(std::sqrt(q / (n - 1)));
}

// The runs as one markdown table, then each group (runs named NAME_sSEED) over its seeds.
std::string table(const std::vector<Row>& rows) {
  std::ostringstream md;
  md << "| run | rotations | Delta_seg (floor) | bands (S + L) | walls | last change of N | arrested | L-band core "
        "(loss) | oscillation p (period) in the window | Delta_l/r rms 0.2-0.7/rot | largest share of an origin L-band kept together | "
        "band events (per rotation) |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows)
    md << "| " << r.name << " | " << fmt(r.rotations, "%.1f") << " | " << fmt(r.delta) << " (" << fmt(r.floor) << ") | "
       << fmt(r.bands, "%.0f") << " (" << fmt(r.small, "%.0f") << " + " << fmt(r.large, "%.0f") << ") | " << r.left << " "
       << r.right << " | " << fmt(r.last_change, "%.1f") << " | " << (r.arrested ? "yes" : "no") << " | "
       << (!r.any_core ? "none" : !r.any_whole ? "never whole" : "lost at " + fmt(r.loss, "%.1f")) << " | " << fmt(r.p)
       << " (" << fmt(r.period) << ") in " << fmt(r.window_from, "%.1f") << "-" << fmt(r.window_to, "%.1f") << " | "
       << fmt(r.band_rms) << " | " << fmt(r.kept) << " | " << fmt(r.events, "%.0f") << " ("
       << fmt(r.events_per_rotation, "%.2g") << ") |\n";
  md << "\n| scenes | seeds | Delta_seg | floor | bands | S-bands | L-bands | arrested | oscillating (p <= 0.01) | "
        "Delta_l/r rms 0.2-0.7/rot | band events per rotation |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<std::string> groups;
  for (const Row& r : rows)
    if (std::find(groups.begin(), groups.end(), r.group) == groups.end()) groups.push_back(r.group);
  for (const std::string& g : groups) {
    std::vector<double> delta, floor, bands, small, large, rate, band_rms;
    int seeds = 0, arrested = 0, oscillating = 0;
    for (const Row& r : rows) {
      if (r.group != g) continue;
      ++seeds;
      delta.push_back(r.delta), floor.push_back(r.floor), bands.push_back(r.bands), small.push_back(r.small),
          large.push_back(r.large), rate.push_back(r.events_per_rotation), band_rms.push_back(r.band_rms);
      arrested += r.arrested;
      oscillating += r.oscillating;
    }
    md << "| " << g << " | " << seeds << " | " << spread(delta) << " | " << spread(floor) << " | " << spread(bands) << " | "
       << spread(small) << " | " << spread(large) << " | " << arrested << " of " << seeds << " | " << oscillating << " of "
       << seeds << " | " << spread(band_rms) << " | " << spread(rate) << " |\n";
  }
  return md.str();
}

void analyse(const AnalyseOptions& opt) {
  fields::RunAnalysisOptions ao;
  ao.origin_rotations = opt.origin;
  ao.oscillation.from = opt.from;
  ao.oscillation.to = opt.to;
  ao.before_merging = opt.before_merging;
  ao.oscillation.significance.surrogates = opt.surrogates;
  if (!opt.table && opt.runs.size() != 1) throw std::runtime_error("analyse: one run file, or several with --table");
  std::vector<Row> rows;
  for (const std::string& path : opt.runs) {
    const fields::h5::File run = fields::h5::File::open(path, fields::h5::File::Mode::read_only);
    const fields::RunAnalysis a = fields::analyse_run(run, ao);
    if (!opt.table) {
      std::printf("%s\n", analysis_json(a).c_str());
      return;
    }
    rows.push_back(row_of(path, a));
  }
  std::printf("%s", table(rows).c_str());
}

void add_analyse(CLI::App& app) {
  auto opt = std::make_shared<AnalyseOptions>();
  CLI::App* cmd = app.add_subcommand(
      "analyse", "Every measure of docs/analysis.md on a run file as one JSON object (read only; no figures)");
  cmd->add_option("runs", opt->runs, "Run file (HDF5, DEM or continuum); several with --table")->required();
  cmd->add_flag("--table", opt->table,
                "A markdown table of the runs instead, then their groups (files named NAME_sSEED) over seeds");
  cmd->add_option("--from", opt->from, "First rotation of the spectral window");
  auto* to = cmd->add_option("--to", opt->to, "Last rotation of the spectral window");
  cmd->add_flag("--before-merging", opt->before_merging,
                "Spectral window from the first frame with a band to the last before the first merging")
      ->excludes(to)
      ->excludes("--from");
  cmd->add_option("--origin", opt->origin, "Rotation of the snapshot whose bands label the grains' origin");
  cmd->add_option("--surrogates", opt->surrogates, "Surrogate fields for the oscillation's significance")
      ->check(CLI::Range(19, 100000));
  cmd->callback([opt]() { guarded("analyse", [&] { analyse(*opt); }); });
}

const CommandRegistration registration{41, add_analyse};

}  // namespace

}  // namespace drumseg::apps
