// Coarsening: Cahn-Hilliard bands merge with a mean band length that grows like log t, and the
// core-mediated model keeps coarsening while the core lives and arrests once it is gone.
#include "helpers.hpp"

#include "continuum/bands.hpp"
#include "continuum/model_file.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace drumseg::continuum::test {

namespace {

// Bands are counted once the field departs from its mean by a tenth of the plateau value 1.
constexpr double kContrast = 0.1;

struct BandHistory {
  std::vector<double> times;
  std::vector<int> bands;
};

BandHistory coarsen(Model& m, const std::vector<double>& times, std::int64_t seed) {
  ModelFile file;
  file.grid = m.grid();
  file.initial.noise = 0.05;
  file.initial.seed = seed;
  SolverSettings s;
  BandHistory run;
  std::vector<double> u(m.grid().cells);
  integrate(m, initial_state(file, m), 0.0, times, s, [&](double t, const std::vector<double>& y) {
    if (t == 0) return;  // the noisy start has no bands yet
    for (int i = 0; i < m.grid().cells; ++i) u[i] = y[m.fields() * i];
    run.times.push_back(t);
    run.bands.push_back(band_count(u, kContrast));
  });
  return run;
}

std::vector<double> log_spaced(double from, double to, int count) {
  std::vector<double> t;
  for (int k = 0; k < count; ++k) t.push_back(from * std::pow(to / from, k / (count - 1.0)));
  return t;
}

struct LineFit {
  double intercept, slope, r2;
};

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
    syy += y[i] * y[i];
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double intercept = (sy - slope * sx) / n;
  const double r = (n * sxy - sx * sy) / std::sqrt((n * sxx - sx * sx) * (n * syy - sy * sy));
  return {intercept, slope, r * r};
}

TEST(CahnHilliardCoarsening, MeanBandLengthGrowsLikeLogT) {
  // Five random starts; their mean band length smooths the staircase of discrete merges.
  const Grid grid{256, 128.0};
  const std::vector<double> times = log_spaced(40, 1500, 40);
  constexpr int kSeeds = 5;
  std::vector<double> lnt, t, length(times.size(), 0.0);
  for (int seed = 1; seed <= kSeeds; ++seed) {
    auto m = make("cahn_hilliard", grid, {{"eta", 0.5}});
    const BandHistory run = coarsen(*m, times, seed);
    ASSERT_EQ(run.bands.size(), times.size());
    EXPECT_LT(run.bands.back(), run.bands.front()) << "seed " << seed;
    for (std::size_t k = 1; k < run.bands.size(); ++k)
      EXPECT_LE(run.bands[k], run.bands[k - 1]) << "seed " << seed << ", t = " << run.times[k];
    for (std::size_t k = 0; k < times.size(); ++k) length[k] += grid.length / run.bands[k] / kSeeds;
  }
  for (double v : times) {
    lnt.push_back(std::log(v));
    t.push_back(v);
  }
  const LineFit log_law = fit_line(lnt, length), linear = fit_line(t, length);
  std::cout << "CH coarsening, t = " << times.front() << " .. " << times.back() << ": mean band length "
            << length.front() << " -> " << length.back() << " xi = " << log_law.intercept << " + " << log_law.slope
            << " ln t, R^2 = " << log_law.r2 << " (linear in t: R^2 = " << linear.r2 << ")\n";
  EXPECT_GT(log_law.slope, 0.0);
  // Averaged over five starts the length follows the log law closely (R^2 = 0.96 measured;
  // single runs are staircases with R^2 0.82-0.95), and ln t describes it better than t does.
  EXPECT_GT(log_law.r2, 0.9);
  EXPECT_GT(log_law.r2, linear.r2);
}

TEST(CoreMediatedCoarsening, ContinuesWhileTheCoreLivesAndArrestsWhenItIsGone) {
  // The core breaks at tau = 5000 rotations; bands are followed to 3 tau. Measured (3 seeds):
  // 25 -> 5..7 bands by t ~ 2000-3700 while the core lives, none lost in [tau, 3 tau]. Without the
  // core (chi = 0) the same start stalls at 13-15 bands (Cahn-Hilliard's exponentially slow merges).
  constexpr double kLifetime = 5000;
  const Grid grid{256, 128.0};
  std::vector<double> times;
  for (int k = 1; k <= 150; ++k) times.push_back(kLifetime * 3 * k / 150);
  auto at = [&](const BandHistory& r, double t) {
    return r.bands[std::lower_bound(r.times.begin(), r.times.end(), t * (1 - 1e-9)) - r.times.begin()];
  };
  const std::map<std::string, double> core = {{"eta", 0.5}, {"chi", 0.7}, {"core_range", 8}, {"core_lifetime", kLifetime}};
  auto control = make("core_mediated", grid, {{"eta", 0.5}, {"chi", 0.0}, {"core_range", 8}, {"core_lifetime", kLifetime}});
  const int without_core = at(coarsen(*control, times, 1), kLifetime);
  for (int seed = 1; seed <= 3; ++seed) {
    auto m = make("core_mediated", grid, core);
    const BandHistory r = coarsen(*m, times, seed);
    const int early = at(r, 0.1 * kLifetime), alive = at(r, kLifetime), late = r.bands.back();
    std::cout << "core_mediated seed " << seed << ": " << early << " bands at 0.1 tau, " << alive << " at tau, " << late
              << " at 3 tau (" << without_core << " at tau without the core)\n";
    // Coarsening continues while the core lives, past where Cahn-Hilliard stalls ...
    EXPECT_LT(alive, early);
    EXPECT_LT(alive, without_core);
    // ... and stops once it is gone: no band lost in the two lifetimes after the break-up.
    EXPECT_EQ(late, alive);
  }
}

}  // namespace

}  // namespace drumseg::continuum::test
