// The CPU backend's pair list (dem/cpu_backend.hpp): the half Verlet list of the pairs within a skin
// of touching, found on the cell grid (dem/cell_grid.hpp) layer range by layer range and joined in
// range order, so that it is the serial list for any number of threads (dem/neighbour_list.cpp); and
// its near list: the pairs of each block's range of the list (dem/block_plan.cpp) within near_skin of
// touching, in list order, refreshed from the list once the grains may have moved half of near_skin
// since (near_travel bounds that). The touching pairs are filtered from it at every step.
#pragma once

#include "dem/cell_grid.hpp"
#include "dem/engine.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace drumseg::dem {

class PairList {
public:
  PairList() = default;
  explicit PairList(const EngineConfig& cfg);

  // Pair k is grains (i()[k], j()[k]) of the sorted order, j past i except where rows wrap.
  const std::vector<std::int32_t>& i() const { return i_; }
  const std::vector<std::int32_t>& j() const { return j_; }
  std::size_t size() const { return i_.size(); }
  // The list of the n grains at x, y, z with radii `radius`, sorted on `grid`. Called by every
  // thread of the team.
  void build(const Team& team, const CellGrid& grid, std::size_t n, const double* x, const double* y,
             const double* z, const double* radius);
  // Moves the pairs whose j precedes their i, among those whose i is `first` or past it, to the end of
  // the list, the others keeping their order; returns where the moved pairs begin.
  std::size_t wrap_to_end(std::int32_t first);

  // The near list, by blocks of the list: a block's near pairs start at its first pair's index.
  double near_skin() const { return near_skin_; }
  // Whether the grains may have moved half the near skin, `travel` bounding that.
  bool near_due(double travel) const { return travel > 0.5 * near_skin_; }
  // Sized for the list and `blocks` blocks, and due.
  void reset_near(int blocks);
  std::int32_t* near_i() { return near_i_.data(); }
  std::int32_t* near_j() { return near_j_.data(); }
  std::size_t& near_count(int block) { return near_count_[static_cast<std::size_t>(block)]; }
  // Whether the near list is due, and the bound on the grains' moves since its refresh.
  bool near_stale() const { return near_stale_; }
  double near_travel() const { return near_travel_; }
  void set_near(bool stale, double travel) {
    near_stale_ = stale;
    near_travel_ = travel;
  }
  void add_near_travel(double move) { near_travel_ += move; }
  // Marks the near list due where its travel bound says so.
  void mark_due() {
    if (near_due(near_travel_)) near_stale_ = true;
  }

private:
  struct Buffer {
    std::vector<std::int32_t> i, j;
    std::size_t count = 0;
    std::vector<unsigned char> within;  // per grain, the portable list search's flags (that build only)
  };
  template <bool Periodic>
  void layer_pairs(const CellGrid& grid, int l0, int l1, std::size_t grains, const double* x, const double* y,
                   const double* z, const double* rad, Buffer& out) const;

  double skin_ = 0, length_ = 0;
  bool periodic_ = false;
  std::vector<std::int32_t> i_, j_;
  std::vector<Buffer> buffers_;            // per range of cell layers, while building
  std::vector<std::int32_t> grain_index_;  // 0, 1, ..., n - 1: the list search's candidates' indices
  double near_skin_ = 0, near_travel_ = 0;
  bool near_stale_ = true;
  std::vector<std::int32_t> near_i_, near_j_;
  std::vector<std::size_t> near_count_;
};

}  // namespace drumseg::dem
