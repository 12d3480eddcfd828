#include "coupling/selection_margin.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

namespace drumseg::coupling {

namespace {

const MarginEntry kTable[] = {
#include "coupling/selection_margin_table.inc"
};

std::array<double, 3> keys(const MarginEntry& e) { return {double(e.cells), double(e.frames), e.noise_u}; }

}  // namespace

CalibratedMargin calibrated_margin(int cells, int frames, double noise_u) {
  const std::array<double, 3> key{double(cells), double(frames), noise_u};
  CalibratedMargin out;
  // Inside: within the grid's range on every key, give or take a quarter (the replicas' noise
  // scatters by a few percent about their grid point's mean).
  out.inside = true;
  for (std::size_t k = 0; k < 3; ++k) {
    double lo = 1e300, hi = 0;
    for (const MarginEntry& e : kTable) lo = std::min(lo, keys(e)[k]), hi = std::max(hi, keys(e)[k]);
    out.inside = out.inside && key[k] >= 0.8 * lo && key[k] <= 1.25 * hi;
  }
  const auto distance = [&](const MarginEntry& e) {
    double d = 0;
    for (std::size_t k = 0; k < 3; ++k) d += std::pow(std::log(key[k] / keys(e)[k]), 2);
    return d;
  };
  out.entry = out.inside ? *std::min_element(std::begin(kTable), std::end(kTable),
                                              [&](const MarginEntry& a, const MarginEntry& b) { return distance(a) < distance(b); })
                         : *std::max_element(std::begin(kTable), std::end(kTable),
                                              [](const MarginEntry& a, const MarginEntry& b) { return a.margin < b.margin; });
  out.margin = out.entry.margin;
  std::ostringstream s;
  s << "margin " << out.margin << " calibrated at " << out.entry.cells << " cells, " << out.entry.frames
    << " frames, noise " << out.entry.noise_u << " of the band amplitude (" << out.entry.exceeding << " of "
    << out.entry.replicas << " fields without dynamics exceeded it)";
  if (!out.inside)
    s << "; this case (" << cells << " cells, " << frames << " frames, noise " << noise_u
      << ") lies outside the calibrated range: the table's largest margin";
  out.source = s.str();
  return out;
}

}  // namespace drumseg::coupling
