// The slab decomposition's arithmetic (dem/slab_plan.hpp).
#include "dem/slab_plan.hpp"

#include "dem/engine_parts.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace drumseg::dem {

int Slabs::owner(int layer) const {
  return static_cast<int>(std::upper_bound(first.begin(), first.end(), layer) - first.begin()) - 1;
}

int Slabs::up(int r) const {
  const int n = ranks();
  if (n == 1) return -1;
  return r + 1 < n ? r + 1 : (periodic ? 0 : -1);
}

int Slabs::down(int r) const {
  const int n = ranks();
  if (n == 1) return -1;
  return r > 0 ? r - 1 : (periodic ? n - 1 : -1);
}

Slabs cut_slabs(int layers, int ranks, bool periodic) {
  if (ranks < 1 || ranks > layers)
    throw std::invalid_argument(std::to_string(ranks) + " ranks: the drum is " + std::to_string(layers) +
                                " cell layers (2 R_L + skin) long, and a rank's slab must hold at least one; run on at "
                                "most " + std::to_string(layers) + " ranks");
  Slabs s;
  s.periodic = periodic;
  s.first.resize(static_cast<std::size_t>(ranks) + 1);
  for (int r = 0; r <= ranks; ++r) s.first[r] = static_cast<int>(static_cast<std::int64_t>(layers) * r / ranks);
  return s;
}

std::vector<std::size_t> block_cuts(std::size_t regular, int nblocks) {
  std::vector<std::size_t> cut(static_cast<std::size_t>(nblocks) + 1);
  for (int b = 0; b <= nblocks; ++b) cut[b] = regular * b / nblocks;
  return cut;
}

int block_of(const std::vector<std::size_t>& cuts, std::size_t at) {
  return static_cast<int>(std::upper_bound(cuts.begin(), cuts.end(), at) - cuts.begin()) - 1;
}

void local_pairs(CellGrid& grid, PairList& list, std::size_t n, const double* x, const double* y, const double* z,
                 const double* radius, std::size_t own, std::size_t owned, LocalPairs& out) {
  SpinBarrier barrier;
  const Team team{0, 1, barrier};
  // The rank's grains are a run of the sorted order, so sorting them again leaves them in place and
  // gives the cells' starts among them; the list search over them finds every pair of their layers in
  // the list's order (the ghosts' layer is whole), and those of the ghosts' layer are another rank's.
  grid.sort(team, n, x, y, z);
  if (!grid.was_sorted()) throw std::logic_error("slab backend: a rank's grains are not in cell order");
  list.build(team, grid, n, x, y, z, radius);
  out.i.clear();
  out.j.clear();
  std::vector<std::int32_t> wrap_i, wrap_j;
  const std::int32_t lo = static_cast<std::int32_t>(own), hi = static_cast<std::int32_t>(own + owned);
  for (std::size_t k = 0; k < list.size(); ++k) {
    const std::int32_t i = list.i()[k], j = list.j()[k];
    if (i < lo || i >= hi) continue;
    // In the axial order only the pairs that wrap the periodic axis have j before i; the list moves
    // them, in their order, to its end (PairList::wrap_to_end).
    if (j < i) {
      wrap_i.push_back(i);
      wrap_j.push_back(j);
    } else {
      out.i.push_back(i);
      out.j.push_back(j);
    }
  }
  out.regular = out.i.size();
  out.i.insert(out.i.end(), wrap_i.begin(), wrap_i.end());
  out.j.insert(out.j.end(), wrap_j.begin(), wrap_j.end());
}

}  // namespace drumseg::dem
