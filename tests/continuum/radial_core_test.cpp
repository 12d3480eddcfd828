// radial_core: bands coarsen while the core connects the S-bands and stop once it is lost, with
// the core's loss, the mergings and the arrest measured by the analysis's own definitions
// (fields/radial_core.hpp, band_history.hpp, coarsening.hpp) on the model's c_small and core_small;
// without the exchange of grains no coarsening goes through the core; a mixed shell keeps its core.
#include "helpers.hpp"

#include "continuum/model_file.hpp"
#include "fields/band_history.hpp"
#include "fields/coarsening.hpp"
#include "fields/radial_core.hpp"
#include "fields/run_fields.hpp"
#include "fields/segregation_series.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

namespace drumseg::continuum::test {

namespace {

// The example's drum (examples/continuum/radial_core_arrest.toml): 128 xi, 256 cells, small-grain
// end bands; frames every 20 rotations to 20000.
const Grid kGrid{256, 128.0};
constexpr double kEnd = 20000, kFrame = 20;
const std::map<std::string, double> kCore = {{"eta", 0.5}, {"phi_amp", 0.45}};

struct Solved {
  fields::RunFields fields;
  double mass_drift = 0;  // largest |mass - mass(0)| / mass(0) over the frames
};

// The model's fields as a run file holds them, from a random start (noise 0.05 about `mean`).
Solved solve_run(Model& m, std::int64_t seed, double mean = 0.0) {
  ModelFile file;
  file.grid = m.grid();
  file.initial.mean = mean;
  file.initial.noise = 0.05;
  file.initial.seed = seed;
  std::vector<double> times;
  for (double t = kFrame; t <= kEnd * (1 + 1e-12); t += kFrame) times.push_back(t);
  Solved r;
  fields::SpaceTimeField shape;
  for (int i = 0; i < kGrid.cells; ++i) shape.z.push_back(kGrid.centre(i));
  shape.length = kGrid.length;
  r.fields.small = shape;
  const bool cored = m.output_fields().size() > 1;
  if (cored) r.fields.core = shape;
  std::vector<double> row(kGrid.cells);
  double mass0 = 0;
  integrate(m, initial_state(file, m), 0.0, times, SolverSettings{}, [&](double t, const std::vector<double>& y) {
    m.output_field(0, t, y.data(), row.data());
    double mass = 0;
    for (double v : row) mass += v * kGrid.dz();
    if (t == 0) mass0 = mass;
    r.mass_drift = std::max(r.mass_drift, std::abs(mass - mass0) / mass0);
    r.fields.small.rotations.push_back(t);
    r.fields.small.values.insert(r.fields.small.values.end(), row.begin(), row.end());
    if (!cored) return;
    m.output_field(1, t, y.data(), row.data());
    r.fields.core->rotations.push_back(t);
    r.fields.core->values.insert(r.fields.core->values.end(), row.begin(), row.end());
  });
  return r;
}

// What `drumseg analyse` reports of a run (fields/run_analysis.cpp, the same calls and options).
struct Analysis {
  fields::Coarsening coarsening;
  std::vector<double> mergings;  // rotations of the band history's merging events
  std::optional<fields::CoreSummary> core;
};

Analysis analyse(const fields::RunFields& f) {
  const auto bands = fields::band_frames(f, fields::BandOptions{});
  const fields::BandHistory history = fields::follow_bands(bands, f.small.rotations);
  Analysis a;
  a.coarsening = fields::coarsening(bands, f.small.rotations, fields::segregation_series(f.small).total);
  for (const fields::BandEvent& e : history.events)
    if (e.type == fields::EventType::merging) a.mergings.push_back(e.rotations);
  a.mergings.erase(std::unique(a.mergings.begin(), a.mergings.end()), a.mergings.end());
  if (f.core) a.core = fields::radial_core(bands, history, *f.core, f.mixed_small_fraction);
  return a;
}

int final_count(const Analysis& a) { return a.coarsening.count.back(); }

// The example's model from seed `seed`, solved once for the tests that read it.
const Solved& with_core(int seed) {
  static std::map<int, Solved> runs;
  if (!runs.count(seed)) {
    auto m = make("radial_core", kGrid, kCore);
    runs.emplace(seed, solve_run(*m, seed));
  }
  return runs.at(seed);
}

TEST(RadialCore, CoarseningStopsWithinAMergingTimeOfTheCoresLoss) {
  for (int seed = 1; seed <= 3; ++seed) {
    const Solved& run = with_core(seed);
    const Analysis a = analyse(run.fields);
    ASSERT_TRUE(a.core && a.core->any_core) << "seed " << seed;
    const double loss = a.core->loss_rotations;
    ASSERT_FALSE(std::isnan(loss)) << "seed " << seed << ": an L-band keeps its core to the end";
    // The merging time: the longest interval between two mergings while the core connected the
    // S-bands (the last one comes when the core breaks): the slowest pace of the coarsening
    // the core carried. Were the bands to go on coarsening after the loss at anything like that
    // pace, another merging would follow within it.
    std::vector<double> before;
    for (double t : a.mergings)
      if (t <= loss) before.push_back(t);
    ASSERT_GE(before.size(), 4u) << "seed " << seed << ": too few mergings to set a merging time";
    double merging_time = 0;
    for (std::size_t k = 1; k < before.size(); ++k) merging_time = std::max(merging_time, before[k] - before[k - 1]);
    const int at_start = a.coarsening.count[std::lower_bound(run.fields.small.rotations.begin(),
                                                             run.fields.small.rotations.end(), 200.0) -
                                            run.fields.small.rotations.begin()];
    std::cout << "radial_core seed " << seed << ": " << at_start << " bands at rotation 200, " << before.size()
              << " mergings to the core's loss at " << loss << " (merging time " << merging_time << "), arrest at "
              << a.coarsening.arrest_rotations << ", " << final_count(a) << " bands at " << kEnd << "\n";
    // The bands coarsened while the core connected them ...
    EXPECT_LT(final_count(a), at_start - 6) << "seed " << seed;
    // ... and stopped with its loss: no merging after it, the analysis's arrest within about one
    // merging time of it (the loss and the last merging are one event resolved to frames, the
    // merging's band whose widening breaks the last core; "one merging time" is the pace the
    // coarsening had, so a band lost later than that would be coarsening without the core), and
    // the arrest held for at least two merging times to the end of the run.
    EXPECT_LE(a.mergings.back(), loss + merging_time) << "seed " << seed;
    EXPECT_LE(std::abs(a.coarsening.arrest_rotations - loss), merging_time) << "seed " << seed;
    EXPECT_GE(kEnd - loss, 2 * merging_time) << "seed " << seed << ": the run is too short to show an arrest";
    EXPECT_TRUE(a.coarsening.arrested) << "seed " << seed;
    // The grains the lost cores gave back stay in the slice: c_small's integral is conserved to
    // round-off throughout (the exchange moves equal amounts; each transport telescopes).
    EXPECT_LT(run.mass_drift, 1e-12) << "seed " << seed;
  }
}

TEST(RadialCore, WithoutTheExchangeNoCoarseningGoesThroughTheCore) {
  // Exchange off: the core can no longer take grains from one S-band and give them to another,
  // and the shell is blocked by pure bands (degenerate mobility) as in Cahn-Hilliard with the
  // same mobility, which stalls at 13-15 bands over this time. The tolerance of 2 bands is one
  // merging (an S-band gone, two L-bands joined) in the first hundreds of rotations, where the
  // core's coupling still shifts the pattern the bands are born with.
  for (int seed = 1; seed <= 2; ++seed) {
    auto off = make("radial_core", kGrid, {{"eta", 0.5}, {"phi_amp", 0.45}, {"exchange_rate", 0}});
    auto ch = make("cahn_hilliard", kGrid, {{"eta", 0.5}, {"phi_amp", 0.45}, {"degenerate_mobility", 1}});
    const int n_off = final_count(analyse(solve_run(*off, seed).fields));
    const int n_ch = final_count(analyse(solve_run(*ch, seed).fields));
    const int n_on = final_count(analyse(with_core(seed).fields));
    std::cout << "seed " << seed << " at " << kEnd << ": " << n_off << " bands without the exchange, " << n_ch
              << " in Cahn-Hilliard, " << n_on << " with the exchange\n";
    EXPECT_GE(n_off, n_ch - 2) << "seed " << seed;
    EXPECT_LT(n_on, n_ch - 4) << "seed " << seed;
  }
}

TEST(RadialCore, AMixedShellKeepsItsCore) {
  // |u0| = 0.7 lies outside the coupled spinodal (docs/models.md: every mode decays) and neutral
  // walls (eta = 0) nucleate no end band, so the shell stays mixed; its core holds w0 = (u0^3 - u0 + chi u0 + beta w_r) / (beta + r chi) > 0 for
  // ever: no parameter is a clock. Small-grain-rich and large-grain-rich mixtures (the latter with
  // the core's least excess, w0 = 0.106).
  for (double mean : {-0.7, 0.7}) {
    auto m = make("radial_core", kGrid, {{"phi_amp", 0.45}});
    const Solved run = solve_run(*m, 1, mean);
    const fields::SpaceTimeField& core = *run.fields.core;
    const double chi = 1.0, beta = 2.0, wr = 0.3, r = 0.3 / 0.7;
    const double w0 = (mean * mean * mean - mean + chi * mean + beta * wr) / (beta + r * chi);
    const std::size_t last = core.n_t() - 1;
    double lowest = 1, contrast = 0;
    for (std::size_t j = 0; j < core.n_z(); ++j)
      contrast = std::max(contrast, std::abs(run.fields.small.at(last, j) - run.fields.small.at(last, 0)));
    for (std::size_t t = 0; t < core.n_t(); ++t)
      for (std::size_t j = 0; j < core.n_z(); ++j) lowest = std::min(lowest, core.at(t, j));
    std::cout << "mean " << mean << ": core_small >= " << lowest << ", at the end " << core.at(last, 0)
              << " (theory " << 0.5 + 0.45 * w0 << ")\n";
    EXPECT_LT(contrast, 1e-3) << "the shell did not stay mixed";
    EXPECT_GT(lowest, run.fields.mixed_small_fraction);
    // After 20000 rotations the core sits at its equilibrium: the start's noise (+-0.05, variance
    // 8e-4) shifts the uniform end state by at most ~ |w0''| var(u) / 2 = 7e-4 in w, 3e-4 in
    // core_small; 1e-3 leaves a margin for that and no room for a decay.
    EXPECT_NEAR(core.at(last, 0), 0.5 + 0.45 * w0, 1e-3);
  }
}

}  // namespace

}  // namespace drumseg::continuum::test
