#include "fields/bands.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace drumseg::fields {

namespace {

struct Run {
  BandKind kind;
  std::size_t first, last;  // inclusive
  std::size_t size() const { return last - first + 1; }
};

std::vector<Run> runs_of(std::span<const double> p, double mean) {
  std::vector<Run> runs;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const BandKind kind = p[i] > mean ? BandKind::small : BandKind::large;
    if (!runs.empty() && runs.back().kind == kind)
      runs.back().last = i;
    else
      runs.push_back({kind, i, i});
  }
  return runs;
}

// Joins run i with its neighbours, which are of the other kind (runs alternate).
void absorb(std::vector<Run>& runs, std::size_t i) {
  const std::size_t lo = i == 0 ? 0 : i - 1;
  const std::size_t hi = std::min(runs.size() - 1, i + 1);
  Run joined{runs[i == 0 ? hi : lo].kind, runs[lo].first, runs[hi].last};
  runs.erase(runs.begin() + static_cast<std::ptrdiff_t>(lo), runs.begin() + static_cast<std::ptrdiff_t>(hi) + 1);
  runs.insert(runs.begin() + static_cast<std::ptrdiff_t>(lo), joined);
}

double run_significance(const Run& r, const RunNoise& noise, double mean) {
  double sum = 0, var = 0;
  for (std::size_t i = r.first; i <= r.last; ++i) {
    sum += noise.values[i] - mean;
    var += noise.sd[i] * noise.sd[i];
  }
  return var > 0 ? std::abs(sum) / std::sqrt(var) : std::numeric_limits<double>::infinity();
}

// What run r needs: less when it lies over a band of its kind of the frame before.
double run_threshold(const Run& r, const RunNoise& noise) {
  if (noise.previous.empty()) return noise.min_significance;
  const signed char own = r.kind == BandKind::small ? 1 : 2;
  for (std::size_t i = r.first; i <= r.last; ++i)
    if (noise.previous[i] == own) return noise.keep_significance;
  return noise.min_significance;
}

// Absorbs the run furthest below its threshold while one is; the runs' significances.
std::vector<double> absorb_insignificant_runs(std::vector<Run>& runs, const RunNoise& noise) {
  const double mean =
      std::accumulate(noise.values.begin(), noise.values.end(), 0.0) / static_cast<double>(noise.values.size());
  std::vector<double> z;
  while (true) {
    z.clear();
    std::size_t weakest = 0;
    double worst = 0;
    for (std::size_t r = 0; r < runs.size(); ++r) {
      z.push_back(run_significance(runs[r], noise, mean));
      const double shortfall = run_threshold(runs[r], noise) - z.back();
      if (shortfall > worst) worst = shortfall, weakest = r;
    }
    if (runs.size() == 1 || worst <= 0) return z;
    absorb(runs, weakest);
  }
}

// Flipping the narrowest short run joins it with its neighbours (runs alternate in kind);
// repeat until every run is wide enough or one run is left.
void absorb_narrow_runs(std::vector<Run>& runs, std::size_t min_width) {
  while (runs.size() > 1) {
    const auto narrowest = std::min_element(runs.begin(), runs.end(),
                                            [](const Run& a, const Run& b) { return a.size() < b.size(); });
    if (narrowest->size() >= min_width) return;
    absorb(runs, static_cast<std::size_t>(narrowest - runs.begin()));
  }
}

// Where the profile, linear between the centres of slices i and i + 1, crosses the mean.
double crossing(std::span<const double> p, std::span<const double> z, std::size_t i, double mean) {
  const double dp = p[i + 1] - p[i];
  const double s = dp == 0 ? 0.5 : std::clamp((mean - p[i]) / dp, 0.0, 1.0);
  return z[i] + s * (z[i + 1] - z[i]);
}

std::vector<double> moving_average(std::span<const double> x, std::size_t stride, std::size_t count,
                                   std::size_t offset, int width) {
  std::vector<double> out(count);
  const auto half = static_cast<std::ptrdiff_t>(width / 2);
  for (std::size_t i = 0; i < count; ++i) {
    const auto lo = std::max<std::ptrdiff_t>(0, static_cast<std::ptrdiff_t>(i) - half);
    const auto hi = std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(count) - 1, static_cast<std::ptrdiff_t>(i) + half);
    double sum = 0;
    for (auto k = lo; k <= hi; ++k) sum += x[offset + static_cast<std::size_t>(k) * stride];
    out[i] = sum / static_cast<double>(hi - lo + 1);
  }
  return out;
}

}  // namespace

std::vector<Band> detect_bands(std::span<const double> profile, std::span<const double> z, double length,
                               int min_width_slices, const RunNoise* noise) {
  if (profile.empty() || profile.size() != z.size())
    throw std::invalid_argument("detect_bands: profile and slice centres differ in size or are empty");
  const double mean = std::accumulate(profile.begin(), profile.end(), 0.0) / static_cast<double>(profile.size());
  std::vector<Run> runs = runs_of(profile, mean);
  absorb_narrow_runs(runs, static_cast<std::size_t>(std::max(1, min_width_slices)));
  std::vector<double> significance(runs.size(), std::numeric_limits<double>::infinity());
  if (noise) {
    if (noise->values.size() != profile.size() || noise->sd.size() != profile.size())
      throw std::invalid_argument("detect_bands: noise and profile differ in size");
    significance = absorb_insignificant_runs(runs, *noise);
    if (runs.size() == 1) return {};  // nothing stands out: a mixed bed
  }
  std::vector<Band> bands;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    Band b;
    b.kind = runs[r].kind;
    b.first_slice = runs[r].first;
    b.last_slice = runs[r].last;
    b.lower = r == 0 ? 0.0 : bands.back().upper;
    b.upper = r + 1 == runs.size() ? length : crossing(profile, z, runs[r].last, mean);
    b.significance = significance[r];
    bands.push_back(b);
  }
  return bands;
}

SpaceTimeField smoothed(const SpaceTimeField& c, const BandOptions& options) {
  c.check("smoothed");
  SpaceTimeField out = c;
  const std::size_t nt = c.n_t(), nz = c.n_z();
  for (std::size_t j = 0; j < nz; ++j) {
    const auto column = moving_average(c.values, nz, nt, j, options.smooth_frames);
    for (std::size_t i = 0; i < nt; ++i) out.values[i * nz + j] = column[i];
  }
  const std::vector<double> by_time = out.values;
  for (std::size_t i = 0; i < nt; ++i) {
    const auto row = moving_average(by_time, 1, nz, i * nz, options.smooth_slices);
    std::copy(row.begin(), row.end(), out.values.begin() + static_cast<std::ptrdiff_t>(i * nz));
  }
  return out;
}

std::vector<std::vector<Band>> detect_band_frames(const SpaceTimeField& c, const BandOptions& options) {
  const SpaceTimeField s = smoothed(c, options);
  std::vector<std::vector<Band>> frames;
  for (std::size_t i = 0; i < s.n_t(); ++i)
    frames.push_back(detect_bands(s.row(i), s.z, s.length, options.min_width_slices));
  return frames;
}

}  // namespace drumseg::fields
