#include "fields/coarsening.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace drumseg::fields {

Coarsening coarsening(const std::vector<std::vector<Band>>& frames, const std::vector<double>& rotations,
                      const std::vector<double>& delta_seg, const CoarseningOptions& options) {
  const std::size_t n = frames.size();
  if (n == 0 || rotations.size() != n || delta_seg.size() != n)
    throw std::invalid_argument("coarsening: need equally many frames, times and Delta_seg values (> 0)");
  Coarsening c;
  double left_small = 0, right_small = 0;
  for (const auto& bands : frames) {
    const auto small = std::count_if(bands.begin(), bands.end(), [](const Band& b) { return b.kind == BandKind::small; });
    c.count.push_back(static_cast<int>(bands.size()));
    c.count_small.push_back(static_cast<int>(small));
    c.count_large.push_back(static_cast<int>(bands.size()) - static_cast<int>(small));
    if (bands.empty()) continue;  // a mixed frame (noisy counts with nothing standing out)
    left_small += bands.front().kind == BandKind::small;
    right_small += bands.back().kind == BandKind::small;
  }
  c.left_wall = frames.back().empty() ? '-' : letter(frames.back().front().kind);
  c.right_wall = frames.back().empty() ? '-' : letter(frames.back().back().kind);
  c.left_wall_small_share = left_small / static_cast<double>(n);
  c.right_wall_small_share = right_small / static_cast<double>(n);

  std::size_t change = 0;
  for (std::size_t i = 1; i < n; ++i)
    if (c.count[i] != c.count[i - 1]) change = i;
  c.last_change_rotations = change == 0 ? std::nan("") : rotations[change];

  const auto tail = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(options.final_fraction * n)));
  double final_value = 0;
  for (std::size_t i = n - tail; i < n; ++i) final_value += delta_seg[i];
  final_value /= static_cast<double>(tail);
  std::size_t plateau = n - 1;
  while (plateau > 0 && std::abs(delta_seg[plateau - 1] - final_value) <= options.plateau_tolerance) --plateau;
  c.plateau_start_rotations = rotations[plateau];

  const std::size_t arrest = std::max(change, plateau);
  c.arrest_rotations = rotations[arrest];
  const double span = rotations.back() - rotations.front();
  // Arrest of nothing is no arrest: a bed in which no band ever stood out has not coarsened.
  const bool any_band = std::any_of(c.count.begin(), c.count.end(), [](int k) { return k > 0; });
  c.arrested = any_band && span > 0 && rotations.back() - c.arrest_rotations >= options.hold_fraction * span;
  return c;
}

}  // namespace drumseg::fields
