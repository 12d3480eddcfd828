// The CPU backend's block plan (dem/cpu_backend.hpp): the pair list (dem/pair_list.hpp) cut into
// blocks between neighbours and the block of pairs that wrap a periodic axis, each with its own
// force buffer over the grains it touches (its window); the buffers are added in block order, so
// that the forces' sums do not depend on the thread count. Also the grains at the rim, and each
// block's slot map (a buffer as long as its window, or a ring) for a pass's owners
// (dem/block_plan.cpp).
#pragma once

#include "dem/cell_grid.hpp"
#include "dem/engine.hpp"
#include "dem/pair_kernel.hpp"
#include "dem/pair_list.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace drumseg::dem {

class BlockPlan {
public:
  // A particle index range [lo, hi) of a block's buffer, at `offset` into the buffers.
  struct Window {
    std::int32_t lo = 0, hi = 0;
    std::size_t offset = 0;
    // Whether it holds any of grains [a, b).
    bool meets(std::int64_t a, std::int64_t b) const { return lo < hi && a < b && lo < b && a < hi; }
  };
  // Its pairs' i fall in `own`, their j in `other`: the same window, except for the block of
  // pairs that wrap around a periodic axis, whose i lie at the end of the order and j at the start.
  struct Block {
    std::size_t pair_begin = 0, pair_end = 0;
    Window own, other;
    bool split = false;
    std::int32_t ahead = 0;   // the largest j - i of its pairs
    std::int32_t behind = 0;  // the largest i - j of its pairs (0 for none): a transverse grid's row that wraps
    // Whether its windows hold any of grains [a, b).
    bool reaches(std::int64_t a, std::int64_t b) const { return own.meets(a, b) || (split && other.meets(a, b)); }
  };
  // Where a block's pairs add their forces: slot (i + oi) & mask of `slots` for grain i, j alike.
  // In a ring (quarter > 0), a chunk's grains, a pair's j past its i and the sweep's lag behind the
  // chunk each span at most a quarter of it (map_slots says why); 0 for a buffer as long as its window.
  struct SlotMap {
    kernel::Slot* slots;
    std::ptrdiff_t oi, oj, mask;
    std::int32_t quarter;
  };

  BlockPlan() = default;
  explicit BlockPlan(const EngineConfig& cfg);

  // The blocks of the list of the n grains sorted on `grid` (moving the wrapping pairs to the end of
  // the list), their windows and the near list's blocks; and the rim, from the build's positions
  // x, y and the radii. Called by every thread of the team, once the list and the positions are whole.
  void plan(const Team& team, const CellGrid& grid, PairList& pairs, std::size_t n, const double* x,
            const double* y, const double* radius);
  const std::vector<Block>& blocks() const { return blocks_; }
  // The blocks' buffers, one after another, a page apart.
  std::vector<kernel::Slot>& slots() { return slots_; }
  // The grains, in the order of the last build, that the cylinder can reach before the next.
  const std::vector<std::int32_t>& rim() const { return rim_; }
  // Two rings for each of `threads` threads, at least.
  void size_rings(std::size_t threads);
  // Each block's slot map, for nt threads and the blocks' owners (-1: none); returns the rings'
  // number. Every thread finds the same maps.
  int map_slots(const int* owner, int nt, SlotMap* map);

private:
  void cut(const CellGrid& grid, PairList& pairs);
  void plan_rim(std::size_t n, const double* x, const double* y, const double* radius);

  double drum_radius_ = 0, skin_ = 0;
  std::int32_t ring_slots_ = 0;
  std::vector<Block> blocks_;
  // Per block, the least and greatest i and j of its pairs (+1), and its largest j - i and i - j.
  struct Span {
    std::int32_t lo_i, hi_i, lo_j, hi_j, ahead, behind;
  };
  std::vector<Span> spans_;
  std::vector<kernel::Slot> slots_;
  std::vector<kernel::Slot> rings_;  // two rings a thread (EngineConfig::ring_slots), a page apart
  std::vector<std::int32_t> rim_;
};

}  // namespace drumseg::dem
