// The slab decomposition's arithmetic (dem/slab_backend.hpp), free of MPI so that its tests run in
// any build: which cell layers a rank owns, which it holds as ghosts, where the pair list's blocks
// are cut, and a rank's part of the pair list.
//
// The axial order sorts the grains by cell layer in z (dem/cell_grid.hpp), so a slab of whole layers
// holds a contiguous range of the sorted grains, and, since the pair list is ordered by its first
// grain, its pairs are a contiguous range of the list's pairs between neighbours (those that wrap a
// periodic axis, the list's last block, are all the last slab's).
#pragma once

#include "dem/cell_grid.hpp"
#include "dem/pair_list.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace drumseg::dem {

struct Slabs {
  std::vector<int> first;  // rank r owns cell layers [first[r], first[r + 1])
  bool periodic = false;

  int ranks() const { return static_cast<int>(first.size()) - 1; }
  int owner(int layer) const;
  // The rank whose first layer rank r holds as ghosts (the pairs of r's last layer reach it), and
  // the rank that holds r's first layer so: the next and the previous rank, around a periodic axis
  // too; -1 for none (one rank, or the ends of a drum with caps).
  int up(int r) const;
  int down(int r) const;
};

// `ranks` slabs of as even a number of a drum's `layers` cell layers as can be; throws
// std::invalid_argument, naming the rank count, where a slab would hold no whole layer.
Slabs cut_slabs(int layers, int ranks, bool periodic);

// Where the pair list's `nblocks` blocks between neighbours begin (and, last, where they end) over
// `regular` such pairs: BlockPlan::cut's even shares.
std::vector<std::size_t> block_cuts(std::size_t regular, int nblocks);
// The block of the pair at position `at` among the regular pairs.
int block_of(const std::vector<std::size_t>& cuts, std::size_t at);

// One rank's part of the pair list, in local indices: its grains, sorted, are the `n` at x, y, z with
// radii `radius`, [own, own + owned) its own and the rest its ghosts (a whole cell layer, before or
// after them). The pairs whose first grain is its own, in list order, the `regular` ones first and
// then those that wrap the periodic axis (j before i); `grid` and `list` are the rank's scratch.
struct LocalPairs {
  std::vector<std::int32_t> i, j;
  std::size_t regular = 0;
};
void local_pairs(CellGrid& grid, PairList& list, std::size_t n, const double* x, const double* y, const double* z,
                 const double* radius, std::size_t own, std::size_t owned, LocalPairs& out);

}  // namespace drumseg::dem
