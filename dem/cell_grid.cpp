// The cell grid (dem/cell_grid.hpp): its axes, the transverse layers' direction and place, and the
// grains' sort by cell.
#include "dem/cell_grid.hpp"

#include "dem/engine_parts.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace drumseg::dem {

int CellGrid::Axis::at(double v) const {
  const int k = static_cast<int>(std::floor((v - origin) / width));
  return k < 0 ? 0 : (k >= count ? count - 1 : k);
}

CellGrid::CellGrid(const EngineConfig& cfg) : drum_radius_(cfg.drum_radius) {
  r_max_ = std::max(cfg.species.radius[small], cfg.species.radius[large]);
  const double reach = 2 * r_max_ + cfg.skin;
  const double width = 2 * cfg.drum_radius;
  const int across = std::max(1, static_cast<int>(width / reach));
  const int along = std::max(1, static_cast<int>(cfg.drum_length / reach));
  if (cfg.periodic && along < 3)
    throw std::invalid_argument("drum.length: a periodic drum must be at least 3 neighbour cells (" +
                                std::to_string(3 * reach) + " m) long");
  // Where the threads' shares meet, their grains are closed after a barrier: about one cell layer
  // of grains at each meeting. Axial shares meet at one cross-section (two in a periodic drum), with
  // 1 / along of the grains each; transverse shares at one plane through the axis, whose layer in the
  // middle of the bed holds about 2 / across (a bed about half the drum's depth).
  using Order = EngineConfig::GridOrder;
  transverse_ = cfg.order == Order::transverse ||
                (cfg.order == Order::automatic && along * (cfg.periodic ? 1 : 2) < across);
  const Axis cross{across, -cfg.drum_radius, width / across, false};
  const Axis axial{along, 0.0, cfg.drum_length / along, cfg.periodic};
  layer_ = transverse_ ? cross : axial;
  row_ = transverse_ ? axial : cross;
  bin_ = {across * x_bins, -cfg.drum_radius, width / (across * x_bins), false};
  reach_margin_ = 1e-9 * cross.width;
}

int CellGrid::cell_of(double x, double y, double z) const {
  const Point g = point(x, y, z);
  return (layer_.at(g.layer) * row_.count + row_.at(g.row)) * bin_.count + bin_.at(g.bin);
}

bool CellGrid::was_sorted() const { return std::is_sorted(cell_id_.begin(), cell_id_.end()); }

void CellGrid::turn_to(std::size_t n, const double* x, const double* y) {
  if (!transverse_) return;
  // Serial, so that the sums, and the order, are the same for any number of threads.
  double sx = 0, sy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sx += x[i];
    sy += y[i];
  }
  const double norm = std::hypot(sx, sy);
  turn_x_ = norm > 0 ? -sy / norm : 1.0;
  turn_y_ = norm > 0 ? sx / norm : 0.0;
}

void CellGrid::place_layers(std::size_t grains, const double* x, const double* y) {
  if (!transverse_) return;
  // A layer starts where two threads' shares are to meet (plan_blocks cuts the blocks there): each
  // thread closes its own grains, but the second closes the first layer above the cut only once the
  // first thread's last block has run, each grain at the cost of its lines crossing between the
  // cores; so the first thread takes `meet_share` of that layer's grains more than half of them, in a
  // histogram of the grains across.
  constexpr int bins = 1024;
  const double radius = drum_radius_, width = layer_.width;
  const Axis across{bins, -radius, 2 * radius / bins, false};
  std::vector<std::int32_t> count(bins, 0);
  for (std::size_t i = 0; i < grains; ++i) ++count[static_cast<std::size_t>(across.at(turn_x_ * x[i] + turn_y_ * y[i]))];
  // The first bin past `share` grains.
  const auto bin_at = [&](double share) {
    int k = 0;
    for (double below = 0; k < bins && below + count[k] <= share; ++k) below += count[k];
    return k;
  };
  const double n = static_cast<double>(grains);
  const int median = bin_at(0.5 * n), end = std::min(bins, median + static_cast<int>(width / across.width));
  const double first_layer = std::accumulate(count.begin() + median, count.begin() + end, 0.0);
  const double cut = across.origin + bin_at(0.5 * (n + meet_share * first_layer)) * across.width;
  const int before = static_cast<int>(std::ceil((cut + radius) / width));
  const int after = static_cast<int>(std::ceil((radius - cut) / width));
  layer_.origin = cut - before * width;
  meet_layer_ = before;
  layer_.count = std::max(1, before + after);
}

void CellGrid::sort(const Team& team, std::size_t grains, const double* x, const double* y, const double* z) {
  const std::int64_t n = static_cast<std::int64_t>(grains);
  const int nt = team.nt;
  if (team.lead()) {
    turn_to(grains, x, y);
    place_layers(grains, x, y);
    cell_start_.resize(static_cast<std::size_t>(row_.count) * bin_.count * layer_.count + 1);
    cell_start_.back() = static_cast<int>(n);
    cell_id_.resize(grains);
    scratch_index_.resize(grains);
    by_layer_.resize(grains);
    layer_counts_.assign(static_cast<std::size_t>(nt) * layer_.count, 0);
  }
  team.sync();
  const int layer = row_.count * bin_.count, nz = layer_.count;
  const GrainRange r = thread_grains(n);
  std::int32_t* cell_id = cell_id_.data();
  std::int64_t* mine = layer_counts_.data() + static_cast<std::ptrdiff_t>(team.t) * nz;
  for (std::int64_t i = r.first; i < r.second; ++i) {
    cell_id[i] = cell_of(x[i], y[i], z[i]);
    ++mine[cell_id[i] / layer];
  }
  team.sync();
  // Stable by layer: a thread's grains of a layer follow those of the layers before and of the
  // threads before it in the layer (each thread adds up the counts for itself).
  std::vector<std::int64_t> at(static_cast<std::size_t>(nz)), layer_start(static_cast<std::size_t>(nz) + 1);
  std::int64_t sum = 0;
  for (int l = 0; l < nz; ++l) {
    layer_start[l] = sum;
    for (int u = 0; u < nt; ++u) {
      if (u == team.t) at[l] = sum;
      sum += layer_counts_[static_cast<std::size_t>(u) * nz + l];
    }
  }
  layer_start[nz] = sum;
  for (std::int64_t i = r.first; i < r.second; ++i) by_layer_[at[cell_id[i] / layer]++] = static_cast<std::int32_t>(i);
  team.sync();
  // Then each layer by cell, stably, and the layer's part of the cells' starts.
  std::vector<std::int32_t> count(static_cast<std::size_t>(layer) + 1);
  for (int l = nz * team.t / nt; l < nz * (team.t + 1) / nt; ++l) {
    std::fill(count.begin(), count.end(), 0);
    const std::int64_t lo = layer_start[l], hi = layer_start[l + 1];
    const int base = l * layer;
    for (std::int64_t k = lo; k < hi; ++k) ++count[cell_id[by_layer_[k]] - base + 1];
    for (int c = 0; c < layer; ++c) count[c + 1] += count[c];
    for (int c = 0; c < layer; ++c) cell_start_[base + c] = static_cast<int>(lo + count[c]);
    for (std::int64_t k = lo; k < hi; ++k) {
      const std::int32_t i = by_layer_[k];
      scratch_index_[lo + count[cell_id[i] - base]++] = i;
    }
  }
  team.sync();
}

}  // namespace drumseg::dem
