#include "fields/radial_core.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace drumseg::fields {

namespace {

// Mean over the band's slices, skipping slices whose core is empty (NaN).
double band_mean(const SpaceTimeField& core, std::size_t frame, const Band& b) {
  double sum = 0;
  int used = 0;
  for (std::size_t j = b.first_slice; j <= b.last_slice; ++j) {
    const double v = core.at(frame, j);
    if (std::isnan(v)) continue;
    sum += v;
    ++used;
  }
  return used > 0 ? sum / used : std::nan("");
}

// Minimum over the band's central part: slices centred in its middle half, else the nearest one.
double central_minimum(const SpaceTimeField& core, std::size_t frame, const Band& b) {
  const double lo = b.lower + 0.25 * b.width(), hi = b.upper - 0.25 * b.width();
  double m = std::numeric_limits<double>::infinity();
  std::size_t nearest = b.first_slice;
  for (std::size_t j = b.first_slice; j <= b.last_slice; ++j) {
    if (std::abs(core.z[j] - b.position()) < std::abs(core.z[nearest] - b.position())) nearest = j;
    const double v = core.at(frame, j);
    if (core.z[j] >= lo && core.z[j] <= hi && !std::isnan(v)) m = std::min(m, v);
  }
  return std::isinf(m) ? core.at(frame, nearest) : m;
}

// Each slice's value averaged over `width` frames centred on each frame (NaN skipped, truncated at
// the record's ends): a DEM core holds tens of grains a slice, and the minimum of raw values over a
// band's slices would sit below their level by their noise.
SpaceTimeField averaged_in_time(const SpaceTimeField& f, int width) {
  SpaceTimeField out = f;
  const auto half = static_cast<std::ptrdiff_t>(std::max(1, width) / 2);
  const auto nt = static_cast<std::ptrdiff_t>(f.n_t());
  for (std::ptrdiff_t t = 0; t < nt; ++t)
    for (std::size_t j = 0; j < f.n_z(); ++j) {
      double sum = 0;
      int used = 0;
      for (auto k = std::max<std::ptrdiff_t>(0, t - half); k <= std::min(nt - 1, t + half); ++k) {
        const double v = f.at(static_cast<std::size_t>(k), j);
        if (!std::isnan(v)) sum += v, ++used;
      }
      out.values[static_cast<std::size_t>(t) * f.n_z() + j] = used > 0 ? sum / used : std::nan("");
    }
  return out;
}

// First index from which every value is below the threshold; size() if the last one is not.
std::size_t start_of_final_loss(const std::vector<double>& v, double threshold) {
  std::size_t i = v.size();
  while (i > 0 && !(v[i - 1] > threshold)) --i;
  return i;
}

}  // namespace

CoreSummary radial_core(const std::vector<std::vector<Band>>& frames, const BandHistory& history,
                        const SpaceTimeField& core, double threshold, int smooth_frames) {
  if (core.n_t() != frames.size()) throw std::invalid_argument("radial_core: core field and bands differ in frames");
  const SpaceTimeField averaged = averaged_in_time(core, smooth_frames);
  CoreSummary s;
  s.threshold = threshold;
  std::map<int, std::size_t> index;
  std::vector<char> frame_has_core(frames.size(), 0);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    for (std::size_t b = 0; b < frames[f].size(); ++b) {
      if (frames[f][b].kind != BandKind::large) continue;
      const int id = history.track_of[f][b];
      auto [it, added] = index.emplace(id, s.bands.size());
      if (added) s.bands.push_back({id, {}, {}, {}, false, 0, 0});
      BandCore& bc = s.bands[it->second];
      bc.rotations.push_back(core.rotations[f]);
      bc.fraction.push_back(band_mean(core, f, frames[f][b]));
      bc.minimum.push_back(central_minimum(averaged, f, frames[f][b]));
      if (bc.minimum.back() > threshold) frame_has_core[f] = 1;
    }
  }
  s.strongest_minimum = std::nan("");
  for (BandCore& bc : s.bands) {
    for (double v : bc.minimum)
      if (!std::isnan(v) && !(v <= s.strongest_minimum)) s.strongest_minimum = v;
    for (double v : bc.fraction) bc.had_core = bc.had_core || v > threshold;
    const std::size_t i = start_of_final_loss(bc.minimum, threshold);
    bc.loss_rotations = bc.had_core && i < bc.minimum.size() ? bc.rotations[i] : std::nan("");
    const std::size_t m = start_of_final_loss(bc.fraction, threshold);
    bc.mean_loss_rotations = bc.had_core && m < bc.fraction.size() ? bc.rotations[m] : std::nan("");
    s.any_core = s.any_core || bc.had_core;
  }
  std::size_t f = frames.size();
  while (f > 0 && !frame_has_core[f - 1]) --f;
  s.any_whole = f > 0;
  s.loss_rotations = s.any_core && f < frames.size() ? core.rotations[f] : std::nan("");
  return s;
}

}  // namespace drumseg::fields
