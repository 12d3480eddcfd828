// The CPU backend's cell grid (dem/cpu_backend.hpp): the drum cut into layers, rows in them and bins
// in those, and the order that sorts the grains by cell (counting sort by layer, then by row and bin
// within each layer, in parallel; the order that of one serial sort for any number of threads).
//
// Layers and rows are as deep as the widest pair's reach (two large radii and the skin), bins a
// fraction of it. The threads' shares of the pair list are runs of layers: they meet where one
// share's last layer reaches the next's first, and those grains wait for that block
// (CpuBackend::forces_and_close). Axial order (EngineConfig::GridOrder): layers in z, rows in y, bins
// in x, so the shares meet at cross-sections, and a periodic drum's two ends meet too. Transverse:
// layers across the cross-section along (turn_x, turn_y), perpendicular to the direction of the
// grains' centroid from the axis at the last sort; rows in z; bins along the centroid's direction.
// The shares then meet near the plane through the axis and the centroid, which crosses the bed
// across its depth (2,000 grains on 2 threads: 214 grains where the threads meet, against 255 with
// layers in x), at a layer start placed where the two threads' steps take about as long
// (place_layers).
#pragma once

#include "dem/engine.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace drumseg::dem {

// The threads of the parallel region a rebuild runs in (dem/engine_parts.hpp).
struct Team;

class CellGrid {
public:
  struct Axis {
    int count = 1;
    double origin = 0, width = 0;
    bool wrap = false;  // the periodic axis: its last cell's neighbour is its first
    int at(double v) const;  // the cell of coordinate v, clamped to the grid
  };
  // A point's coordinates on the grid's axes.
  struct Point {
    double layer, row, bin;
  };

  CellGrid() = default;
  // The grid of a drum; throws where a periodic drum is under 3 cells long.
  explicit CellGrid(const EngineConfig& cfg);

  // Whether the layers run across the cross-section (EngineConfig::GridOrder).
  bool transverse() const { return transverse_; }
  const Axis& layers() const { return layer_; }
  const Axis& rows() const { return row_; }
  const Axis& bins() const { return bin_; }
  // Transverse: the layer at whose start place_layers put two threads' meeting.
  int meet_layer() const { return meet_layer_; }
  // The larger radius, and the room for the rounding of the cells' bounds in the list search.
  double r_max() const { return r_max_; }
  double reach_margin() const { return reach_margin_; }

  Point point(double x, double y, double z) const {
    if (!transverse_) return {z, y, x};
    return {turn_x_ * x + turn_y_ * y, z, turn_x_ * y - turn_y_ * x};
  }
  int cell_of(double x, double y, double z) const;
  // The cells' starts in the sorted order (by layer, row, bin; the last: the grain count).
  const std::vector<int>& starts() const { return cell_start_; }
  // The first sorted grain of cell layer k (k = layers().count: the grain count), from the last sort.
  std::int32_t layer_first(int k) const {
    return cell_start_[static_cast<std::size_t>(k) * static_cast<std::size_t>(row_.count * bin_.count)];
  }
  // The last sort's order: its k-th grain is grain order()[k] of the positions it sorted.
  const std::int32_t* order() const { return scratch_index_.data(); }
  // Whether the grains the last sort read were in cell order already.
  bool was_sorted() const;

  // The grains' cells, the order that sorts them by cell, stably, and the cells' starts in it: by
  // layer, then within each layer, in parallel. Transversely, the layers' direction and place
  // first (turn_to, place_layers). Called by every thread of the team.
  void sort(const Team& team, std::size_t n, const double* x, const double* y, const double* z);

private:
  // The transverse layers' direction, from the centroid of the n grains at x, y (a unit vector).
  void turn_to(std::size_t n, const double* x, const double* y);
  // The transverse layers' origin and number, from the grains at x, y across that direction.
  void place_layers(std::size_t n, const double* x, const double* y);

  Axis layer_, row_, bin_;
  bool transverse_ = false;
  int meet_layer_ = 0;
  double drum_radius_ = 0;
  double turn_x_ = 1, turn_y_ = 0;
  double reach_margin_ = 0;
  double r_max_ = 0;
  std::vector<int> cell_start_;  // CSR over sorted particles, by bin
  std::vector<std::int32_t> scratch_index_, by_layer_, cell_id_;
  std::vector<std::int64_t> layer_counts_;  // per thread and layer, the sort's counts
};

}  // namespace drumseg::dem
