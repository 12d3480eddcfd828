// The AIC margin of `drumseg select` calibrated by parametric bootstrap (docs/coupling.md,
// Selection). Null fields without dynamics (the start profile held: the frozen baseline's own
// model) with run B's counting noise and run C's frame correlation, at a small grid of (cells,
// frames, noise); every candidate fitted as `select` fits them. Per replica, T = the largest drop
// of the AIC below the baseline's among the converged models whose held-out error is not worse:
// select leaves the baseline for a model exactly when T > margin. A grid point's margin is the
// smallest (>= 0) that at most kFalseRate of its replicas exceed.
// Usage: selection_margin REPLICAS RAW.csv TABLE.inc [POINT...]
//   RAW.csv: one row per replica and model; TABLE.inc: the rows coupling/selection_margin.cpp reads;
//   POINT: indices into kGrid (default: all), so that the grid can be run in parts and concatenated.
#include "coupling/select.hpp"
#include "../tests/coupling/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

using namespace drumseg::coupling;

namespace {

struct GridPoint {
  int cells;
  double interval;       // rotations between frames
  double slice_volume;   // small-grain volumes per slice
};

// Frames 0.5 and 0.25 rotation apart over a 14-rotation window (28 and 56 fitted frames), 12 and
// 24 cells; run B's slice volume and 4 times it (half the noise) at the smallest size.
const GridPoint kGrid[] = {{12, 0.5, testing::kRunBSliceVolume},
                           {12, 0.25, testing::kRunBSliceVolume},
                           {24, 0.5, testing::kRunBSliceVolume},
                           {24, 0.25, testing::kRunBSliceVolume},
                           {12, 0.5, 4 * testing::kRunBSliceVolume}};
constexpr unsigned kFirstSeed = 1001;  // apart from the seeds of tests/coupling/select_test.cpp

FitOptions options() {
  FitOptions o;
  o.from = 0;
  o.to = 14;
  o.profile = false;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: selection_margin REPLICAS RAW.csv TABLE.inc [POINT...]\n");
    return 2;
  }
  const int replicas = std::atoi(argv[1]);
  if (replicas < 1) {
    std::fprintf(stderr, "selection_margin: REPLICAS must be >= 1\n");
    return 2;
  }
  std::ofstream raw(argv[2]), table(argv[3]);
  if (!raw || !table) {
    std::fprintf(stderr, "selection_margin: cannot write %s or %s\n", argv[2], argv[3]);
    return 2;
  }
  std::vector<GridPoint> grid;
  for (int a = 4; a < argc; ++a) {
    const int i = std::atoi(argv[a]);
    if (i < 0 || i >= static_cast<int>(std::size(kGrid))) {
      std::fprintf(stderr, "selection_margin: POINT %s is not in 0..%zu\n", argv[a], std::size(kGrid) - 1);
      return 2;
    }
    grid.push_back(kGrid[i]);
  }
  if (grid.empty()) grid.assign(std::begin(kGrid), std::end(kGrid));
  raw << "cells,frames,noise_u,seed,model,converged,aic_drop,holdout_not_worse\n";
  table << "// cells, frames, noise_u, margin, replicas, exceeding the margin, exceeding 10\n"
        << "// written by: build/bench/selection_margin";
  for (int a = 1; a < argc; ++a) table << " " << (a == 2 ? "RAW.csv" : a == 3 ? "TABLE.inc" : argv[a]);
  table << "\n";
  const FitOptions o = options();
  for (const GridPoint& g : grid) {
    testing::Truth t = testing::cahn_hilliard_truth(g.cells);
    t.parameters.emplace_back("D0", 0.0);
    t.interval = g.interval;
    t.slice_volume = g.slice_volume;
    t.correlation = testing::kRunCFrameCorrelation;
    std::vector<double> drops;
    double noise_sum = 0;
    int frames = 0;
    for (int r = 0; r < replicas; ++r) {
      const unsigned seed = kFirstSeed + static_cast<unsigned>(r);
      const Observations obs = testing::synthetic(t, seed);
      frames = static_cast<int>(resolve_window(obs, o).frames.size());
      const double noise_u = obs.small.noise / obs.phi_amp;
      noise_sum += noise_u;
      const Selection s = select_model(obs, o, std::numeric_limits<double>::infinity());
      const Candidate* base = nullptr;
      for (const Candidate& c : s.ranking)
        if (c.model == kFrozen && c.eligible()) base = &c;
      if (!base) {
        std::fprintf(stderr, "selection_margin: the baseline did not converge (cells %d, seed %u)\n", g.cells, seed);
        return 3;
      }
      double worst = -std::numeric_limits<double>::infinity();
      for (const Candidate& c : s.ranking) {
        if (&c == base || !c.ok) continue;
        const double drop = base->aic_small - c.aic_small;
        const bool holdout = !(c.fit.holdout_error > base->fit.holdout_error);
        raw << g.cells << "," << frames << "," << noise_u << "," << seed << "," << c.model << "," << c.fit.converged
            << "," << drop << "," << holdout << "\n";
        if (c.eligible() && holdout) worst = std::max(worst, drop);
      }
      raw.flush();
      drops.push_back(worst);
    }
    std::sort(drops.begin(), drops.end(), std::greater<>());
    const auto allowed = static_cast<std::size_t>(std::floor(kFalseSelectionRate * replicas));
    const double margin = std::max(0.0, drops[allowed]);
    const auto exceeding = [&](double m) { return std::count_if(drops.begin(), drops.end(), [&](double d) { return d > m; }); };
    char row[200];
    std::snprintf(row, sizeof row, "{%d, %d, %.4f, %.3f, %d, %ld, %ld},\n", g.cells, frames, noise_sum / replicas, margin,
                  replicas, static_cast<long>(exceeding(margin)), static_cast<long>(exceeding(10)));
    table << row;
    table.flush();
    std::fputs(row, stdout);
    std::fflush(stdout);
  }
  return 0;
}
