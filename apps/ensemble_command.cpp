// `drumseg ensemble`: the figures of a campaign, across runs. Runs named NAME_sSEED form the group
// NAME (as `drumseg analyse --table` groups them); each figure has a panel per group with a line per
// seed, so that what a claim rests on is seen over seeds and beside the noise floor.
#include "apps/commands.hpp"
#include "apps/figures.hpp"
#include "apps/plot_kit.hpp"
#include "apps/run_group.hpp"

#include "fields/run_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace drumseg::apps {

namespace {

using namespace plot;

struct EnsembleOptions {
  std::vector<std::string> runs;
  std::string output;
  int surrogates = 99;
  bool before_merging = false;  // the spectra before each run's first merging (analyse --before-merging)
};

struct Member {
  RunName name;
  fields::RunAnalysis a;
};

struct Group {
  std::string name;
  std::vector<const Member*> members;
};

// Panels in a grid of `columns`, left to right then down; the page's top 8 % holds the title.
struct Grid {
  std::size_t count, columns;
  std::size_t rows() const { return (count + columns - 1) / columns; }
  void select(plstream& pls, std::size_t k, double left = 0.16, double right = 0.03) const {
    const double w = 1.0 / static_cast<double>(columns), h = 0.92 / static_cast<double>(rows());
    const double x = static_cast<double>(k % columns) * w, y = 0.92 - static_cast<double>(k / columns + 1) * h;
    pls.vpor(x + left * w * static_cast<double>(columns) / 2, x + w - right, y + 0.16 * h, y + h - 0.14 * h);
  }
};

Grid grid_of(std::size_t n) { return {n, std::min<std::size_t>(n, 2)}; }

std::unique_ptr<plstream> grid_page(const std::string& png, const Grid& grid) {
  return page(png, static_cast<int>(560 * grid.columns), static_cast<int>(380 * grid.rows() + 60));
}

void title(plstream& pls, const std::string& text) {
  pls.vpor(0, 1, 0.92, 1);
  pls.wind(0, 1, 0, 1);
  pls.col0(ink);
  pls.ptex(0.5, 0.45, 1, 0, 0.5, text.c_str());
}

double last_rotation(const Group& g) {
  double r = 0;
  for (const Member* m : g.members) r = std::max(r, m->a.fields.small.rotations.back());
  return r;
}

std::string seeds_legend(const Group& g) {
  std::string s = g.name;
  for (std::size_t k = 0; k < g.members.size(); ++k)
    if (!g.members[k]->name.seed.empty()) s += (k ? ", " : ": seeds ") + g.members[k]->name.seed;
  return s;
}

// Seed k's colour, the same in every figure.
int seed_colour(const Group& g, const Member* m) {
  return series(static_cast<int>(std::find(g.members.begin(), g.members.end(), m) - g.members.begin()));
}

void seed_key(plstream& pls, const Group& g) {
  // One line of coloured seed names: PLplot has no inline colour change, so each is placed in turn.
  pls.col0(ink);
  pls.mtex("t", 0.6, 0.0, 0.0, g.name.c_str());
  // The seeds start after the group's name, at about 0.028 of the panel's width a character.
  double at = std::max(0.18, 0.028 * (static_cast<double>(g.name.size()) + 1.5));
  for (const Member* m : g.members) {
    if (m->name.seed.empty()) continue;
    pls.col0(seed_colour(g, m));
    pls.mtex("t", 0.6, at, 0.0, ("s" + m->name.seed).c_str());
    at += 0.07;
  }
  pls.col0(ink);
}

// Panel k's frame: its viewport, window, box and axis labels.
void panel(plstream& pls, const Grid& grid, std::size_t k, double x1, double y0, double y1, const char* xl,
           const char* yl) {
  grid.select(pls, k);
  pls.wind(0, x1, y0, y1);
  pls.col0(ink);
  pls.box("bcnst", 0, 0, "bcnstv", 0, 0);
  pls.mtex("b", 2.6, 0.5, 0.5, xl);
  pls.mtex("l", 3.6, 0.5, 0.5, yl);
}

void spacetime(const std::vector<Group>& groups, const std::string& png) {
  std::size_t columns = 1;
  for (const Group& g : groups) columns = std::max(columns, g.members.size());
  const std::size_t rows = groups.size();
  auto pls = page(png, static_cast<int>(std::max<std::size_t>(3, columns) * 360), static_cast<int>(480 * rows + 60));
  grey_map(*pls);
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < groups[r].members.size(); ++c) {
      const Member& m = *groups[r].members[c];
      const auto& f = m.a.fields.small;
      std::vector<double> v(f.values.size());
      double mean = 0;
      for (double x : f.values) mean += x / static_cast<double>(f.values.size());
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = mean > 0 ? f.values[i] / mean : 0;
      const double w = 1.0 / static_cast<double>(columns), h = 0.94 / static_cast<double>(rows);
      const double x = static_cast<double>(c) * w, y = 0.94 - static_cast<double>(r + 1) * h;
      pls->vpor(x + 0.3 * w, x + w - 0.08 * w, y + 0.24 * h, y + h - 0.12 * h);
      pls->wind(0, f.length * cm, f.rotations.front(), f.rotations.back());
      draw_image(*pls, f, v, 0, 2);
      pls->col0(ink);
      // Ticks at half the drum's length: the panels are narrow, and finer labels run into each other.
      pls->box("bcnst", f.length * cm / 2, 0, "bcnstv", 0, 0);
      pls->mtex("t", 1.0, 0.5, 0.5, m.name.name.c_str());
      pls->mtex("b", 2.6, 0.5, 0.5, "z [cm]");
      if (c == 0) pls->mtex("l", 3.7, 0.5, 0.5, "t [rotations]");
    }
  title(*pls, "c#ds#u(z, t) / its mean: white 0, black 2 (rich in small grains)");
}

void segregation(const std::vector<Group>& groups, const std::string& png) {
  const Grid grid = grid_of(groups.size());
  auto pls = grid_page(png, grid);
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const Group& g = groups[k];
    panel(*pls, grid, k, last_rotation(g), 0, 1, "t [rotations]", "#gD#dseg#u");
    for (const Member* m : g.members) {
      plot_series(*pls, m->a.fields.small.rotations, m->a.segregation.total, seed_colour(g, m));
      if (!m->a.floor) continue;
      pls->lsty(2);
      plot_series(*pls, m->a.fields.small.rotations, m->a.floor->total, seed_colour(g, m));
      pls->lsty(1);
    }
    seed_key(*pls, g);
  }
  title(*pls, "#gD#dseg#u(t), a colour per seed; dashed: a random mixture's at the run's counts");
}

void band_count(const std::vector<Group>& groups, const std::string& png) {
  const Grid grid = grid_of(groups.size());
  int top = 1;
  for (const Group& g : groups)
    for (const Member* m : g.members)
      for (int n : m->a.coarsening.count) top = std::max(top, n);
  auto pls = grid_page(png, grid);
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const Group& g = groups[k];
    panel(*pls, grid, k, last_rotation(g), 0, top + 1, "t [rotations]", "bands N");
    // Offset a little per seed, so that equal counts do not hide one another.
    for (std::size_t s = 0; s < g.members.size(); ++s) {
      const Member* m = g.members[s];
      std::vector<double> n;
      for (int c : m->a.coarsening.count) n.push_back(c + 0.06 * static_cast<double>(s));
      plot_series(*pls, m->a.fields.small.rotations, n, seed_colour(g, m));
    }
    seed_key(*pls, g);
  }
  title(*pls, "N(t) of the bands standing out from the noise, a colour per seed (offset 0.06 each)");
}

// Per frame, the strongest L-band core: the largest central minimum over the frame's L-bands. The
// cores are lost, as docs/analysis.md defines it, once this stays at or below the threshold.
std::vector<double> strongest_core(const fields::RunAnalysis& a) {
  const auto& r = a.fields.small.rotations;
  std::vector<double> best(r.size(), NAN);
  if (!a.core) return best;
  for (const auto& band : a.core->bands)
    for (std::size_t i = 0; i < band.rotations.size(); ++i) {
      const auto at = std::lower_bound(r.begin(), r.end(), band.rotations[i]) - r.begin();
      if (at >= static_cast<long>(r.size()) || !std::isfinite(band.minimum[i])) continue;
      double& b = best[static_cast<std::size_t>(at)];
      b = std::isnan(b) ? band.minimum[i] : std::max(b, band.minimum[i]);
    }
  return best;
}

// A series broken where it is NaN (frames without an L-band).
void plot_gapped(plstream& pls, const std::vector<double>& x, const std::vector<double>& y, int colour) {
  std::vector<double> xs, ys;
  for (std::size_t i = 0; i <= y.size(); ++i) {
    if (i < y.size() && std::isfinite(y[i])) {
      xs.push_back(x[i]), ys.push_back(y[i]);
      continue;
    }
    if (xs.size() > 1) plot_series(pls, xs, ys, colour);
    xs.clear(), ys.clear();
  }
}

void core(const std::vector<Group>& groups, const std::string& png) {
  const Grid grid = grid_of(groups.size());
  auto pls = grid_page(png, grid);
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const Group& g = groups[k];
    panel(*pls, grid, k, last_rotation(g), 0, 1, "t [rotations]", "core's small fraction");
    for (const Member* m : g.members) {
      plot_gapped(*pls, m->a.fields.small.rotations, strongest_core(m->a), seed_colour(g, m));
      if (!m->a.core) continue;
      const double t = m->a.core->threshold;
      PLFLT xs[2] = {0, last_rotation(g)}, ys[2] = {t, t};
      pls->col0(ink);
      pls->lsty(2);
      pls->line(2, xs, ys);
      pls->lsty(1);
    }
    seed_key(*pls, g);
  }
  title(*pls, "strongest L-band core (largest central minimum), a colour per seed; dashed: threshold");
}

void spectra(const std::vector<Group>& groups, const std::string& png) {
  const Grid grid = grid_of(groups.size());
  auto pls = grid_page(png, grid);
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const Group& g = groups[k];
    double hi = -INFINITY, f1 = 0;
    for (const Member* m : g.members) {
      const auto& s = m->a.oscillation.left;
      for (std::size_t i = 1; i < s.power.size(); ++i) hi = std::max(hi, std::log10(std::max(s.power[i], 1e-300)));
      if (!s.frequency.empty()) f1 = std::max(f1, std::min(1.0, s.frequency.back()));
    }
    if (!std::isfinite(hi) || f1 <= 0) continue;
    panel(*pls, grid, k, f1, hi - 5, hi + 0.3, "frequency [1/rotation]", "log#d10#u power of #gD#dleft#u");
    std::string ps = "p:";
    for (const Member* m : g.members) {
      const auto& s = m->a.oscillation.left;
      std::vector<double> f, lp;
      for (std::size_t i = 1; i < s.power.size(); ++i) f.push_back(s.frequency[i]), lp.push_back(std::log10(std::max(s.power[i], 1e-300)));
      plot_series(*pls, f, lp, seed_colour(g, m));
      ps += " " + fixed(m->a.oscillation.significance.p_value, 2);
    }
    seed_key(*pls, g);
    pls->col0(ink);
    pls->mtex("t", -1.5, 0.97, 1.0, ps.c_str());
  }
  title(*pls, "#gD#dleft#u's spectrum in each run's window, a colour per seed; p: the 2-D line's");
}

void ensemble(const EnsembleOptions& opt) {
  namespace fs = std::filesystem;
  fields::RunAnalysisOptions ao;
  ao.oscillation.significance.surrogates = opt.surrogates;
  ao.before_merging = opt.before_merging;
  // Every file opened before any is analysed: a bad one is refused at once, alone on stderr.
  std::vector<fields::h5::File> files;
  for (const std::string& path : opt.runs) {
    if (!fs::is_regular_file(path)) throw std::runtime_error(path + ": no such run file");
    files.push_back(fields::h5::File::open(path, fields::h5::File::Mode::read_only));
  }
  std::vector<std::unique_ptr<Member>> members;
  for (std::size_t k = 0; k < files.size(); ++k) {
    std::cerr << "drumseg ensemble: analysing " << opt.runs[k] << "\n";
    members.push_back(std::make_unique<Member>(Member{run_name(opt.runs[k]), fields::analyse_run(files[k], ao)}));
  }
  std::vector<Group> groups;
  for (const auto& m : members) {
    auto g = std::find_if(groups.begin(), groups.end(), [&](const Group& x) { return x.name == m->name.group; });
    if (g == groups.end()) groups.push_back({m->name.group, {}}), g = groups.end() - 1;
    g->members.push_back(m.get());
  }
  fs::create_directories(opt.output);
  const struct {
    const char* file;
    void (*draw)(const std::vector<Group>&, const std::string&);
    const char* caption;
  } figures[] = {
      {"spacetime.png", spacetime, "c_s(z, t) of every run, a row per group (the paper's fig. 3 over seeds)"},
      {"delta_seg.png", segregation, "Delta_seg(t) and its random-mixture floor (figs. 2 and 4a over seeds)"},
      {"band_count.png", band_count, "N(t) of the bands that stand out from the noise (the mergings)"},
      {"core.png", core, "the strongest L-band core and the threshold (core loss)"},
      {"spectra.png", spectra, "the spectrum of Delta_left and the 2-D line's p (the oscillation, fig. 4b)"},
  };
  std::ofstream md(fs::path(opt.output) / "ensemble.md");
  md << "# Ensemble figures\n\nMade by `drumseg ensemble";
  for (const std::string& r : opt.runs) md << " " << fs::path(r).filename().string();
  md << "`; groups:";
  for (const Group& g : groups) md << " " << seeds_legend(g) << ";";
  md << " docs/analysis.md defines the measures. The spectra's windows: "
     << (opt.before_merging ? "from each run's first band to its first merging" : "each run whole") << ".\n\n";
  for (const auto& f : figures) {
    std::cerr << "drumseg ensemble: " << f.file << "\n";
    f.draw(groups, (fs::path(opt.output) / f.file).string());
    md << "![" << f.caption << "](" << f.file << ")\n\n" << f.caption << ".\n\n";
  }
  std::printf("drumseg ensemble: %zu runs in %zu groups; figures and ensemble.md in %s\n", members.size(), groups.size(),
              opt.output.c_str());
}

void add_ensemble(CLI::App& app) {
  auto opt = std::make_shared<EnsembleOptions>();
  CLI::App* cmd = app.add_subcommand(
      "ensemble", "Figures across runs (a panel per group NAME of files NAME_sSEED, a line per seed) and ensemble.md");
  cmd->add_option("runs", opt->runs, "Run files (HDF5; a campaign's compact copies)")->required();
  cmd->add_option("-o,--output", opt->output, "Folder for the figures")->required();
  cmd->add_option("--surrogates", opt->surrogates, "Surrogate fields for the oscillation's significance")
      ->capture_default_str()
      ->check(CLI::Range(19, 100000));
  cmd->add_flag("--before-merging", opt->before_merging,
                "Spectra from each run's first band to the last frame before its first merging");
  cmd->callback([opt]() { guarded("ensemble", [&] { ensemble(*opt); }); });
}

const CommandRegistration registration{47, add_ensemble};

}  // namespace

}  // namespace drumseg::apps
