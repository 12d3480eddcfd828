#include "fields/radial_core.hpp"

#include <cmath>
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

// First index from which every value is below the threshold; size() if the last one is not.
std::size_t start_of_final_loss(const std::vector<double>& v, double threshold) {
  std::size_t i = v.size();
  while (i > 0 && !(v[i - 1] > threshold)) --i;
  return i;
}

}  // namespace

CoreSummary radial_core(const std::vector<std::vector<Band>>& frames, const BandHistory& history,
                        const SpaceTimeField& core, double threshold) {
  if (core.n_t() != frames.size()) throw std::invalid_argument("radial_core: core field and bands differ in frames");
  CoreSummary s;
  s.threshold = threshold;
  std::map<int, std::size_t> index;
  std::vector<char> frame_has_core(frames.size(), 0);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    for (std::size_t b = 0; b < frames[f].size(); ++b) {
      if (frames[f][b].kind != BandKind::large) continue;
      const int id = history.track_of[f][b];
      auto [it, added] = index.emplace(id, s.bands.size());
      if (added) s.bands.push_back({id, {}, {}, false, 0});
      BandCore& bc = s.bands[it->second];
      const double v = band_mean(core, f, frames[f][b]);
      bc.rotations.push_back(core.rotations[f]);
      bc.fraction.push_back(v);
      if (v > threshold) frame_has_core[f] = 1;
    }
  }
  for (BandCore& bc : s.bands) {
    for (double v : bc.fraction) bc.had_core = bc.had_core || v > threshold;
    const std::size_t i = start_of_final_loss(bc.fraction, threshold);
    bc.loss_rotations = bc.had_core && i < bc.fraction.size() ? bc.rotations[i] : std::nan("");
    s.any_core = s.any_core || bc.had_core;
  }
  std::size_t f = frames.size();
  while (f > 0 && !frame_has_core[f - 1]) --f;
  s.loss_rotations = s.any_core && f < frames.size() ? core.rotations[f] : std::nan("");
  return s;
}

}  // namespace drumseg::fields
