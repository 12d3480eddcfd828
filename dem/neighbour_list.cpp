// The grains' sort by cell (CpuBackend, in the order of the cell grid, dem/cell_grid.hpp) and the
// pair list (dem/pair_list.hpp), built layer range by layer range.
#include "dem/engine_parts.hpp"

#include "dem/walls.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace drumseg::dem {

PairList::PairList(const EngineConfig& cfg)
    : skin_(cfg.skin), length_(cfg.drum_length), periodic_(cfg.periodic), near_skin_(near_skin_fraction * cfg.skin) {}

void CpuBackend::sort_by_cell(const Team& team, bool columns) {
  const std::size_t n = p_.size();
  // Inside advance() the records are the state: their positions are copied to the arrays, sorted
  // with them, and the records sorted too, with the axial positions wrapped.
  std::vector<std::vector<double>*> arrays = {&p_.x, &p_.y, &p_.z, &p_.radius, &p_.inv_mass, &p_.inv_inertia};
  if (columns)
    arrays.insert(arrays.end(), {&p_.vx, &p_.vy, &p_.vz, &p_.wx, &p_.wy, &p_.wz, &p_.fx, &p_.fy, &p_.fz, &p_.tx,
                                 &p_.ty, &p_.tz});
  const int count = static_cast<int>(arrays.size());
  if (team.lead()) {
    scratch_d_.resize(static_cast<std::size_t>(count));
    for (int a = 0; a < count; ++a) scratch_d_[a].resize(n);
    species_scratch_.resize(n);
    id_scratch_.resize(n);
    label_scratch_.resize(n);
    if (!columns) {
      pos_scratch_.resize(n);
      mot_scratch_.resize(n);
    }
  }
  const GrainRange r = thread_grains(static_cast<std::int64_t>(n));
  double *x = p_.x.data(), *y = p_.y.data(), *z = p_.z.data();
  if (!columns)
    for (std::int64_t i = r.first; i < r.second; ++i) {
      x[i] = pos_[i].x;
      y[i] = pos_[i].y;
      z[i] = pos_[i].z;
    }
  if (cfg_.periodic) {
    const PeriodicAxis axis{cfg_.drum_length};
    for (std::int64_t i = r.first; i < r.second; ++i) z[i] = axis.wrap(z[i]);
  }
  team.sync();
  grid_.sort(team, n, x, y, z);

  // Counting sort is stable: an already sorted state maps to itself (resume relies on it).
  // Each array is gathered into its own scratch array and swapped, so capacity is reused. By grain
  // range (thread_grains), not by array: split by array, half of every thread's grains would sit in
  // the other core's cache after every rebuild.
  const std::int32_t* order = grid_.order();
  for (int a = 0; a < count; ++a) {
    const double* v = arrays[a]->data();
    double* tmp = scratch_d_[a].data();
    for (std::int64_t k = r.first; k < r.second; ++k) tmp[k] = v[order[k]];
  }
  for (std::int64_t k = r.first; k < r.second; ++k) {
    species_scratch_[k] = p_.species[order[k]];
    id_scratch_[k] = p_.id[order[k]];
    label_scratch_[k] = p_.label[order[k]];
  }
  if (!columns) {
    const double* wrapped = scratch_d_[2].data();
    for (std::int64_t k = r.first; k < r.second; ++k) {
      pos_scratch_[k] = pos_[order[k]];
      pos_scratch_[k].z = wrapped[k];
      mot_scratch_[k] = mot_[order[k]];
    }
  }
  team.sync();
  if (team.lead()) {
    for (int a = 0; a < count; ++a) arrays[a]->swap(scratch_d_[a]);
    p_.species.swap(species_scratch_);
    p_.id.swap(id_scratch_);
    p_.label.swap(label_scratch_);
    if (cfg_.table.spring) history_.permute(order);
    if (!columns) {
      pos_.swap(pos_scratch_);
      mot_.swap(mot_scratch_);
    }
  }
  team.sync();
}

// The pairs of the cell layers [l0, l1) in serial order. A grain's candidates are the later grains
// of its own row and the grains of the row above and of the three rows of the next layer (the half
// stencil of 13 cells of a row's depth), each row's within the grain's reach in bins: one contiguous
// run of the sorted grains. A row or layer beyond that reach is left out. Against a gathered stencil
// of whole cells (their 3 x 3 x 3 cells about the grain's), run B's grains test 44 candidates a grain
// at every build instead of 94, in 3.7 runs. Where the rows wrap (transverse, periodic), the last
// row's row above is the layer's first, whose grains come before it: the only pairs with j < i.
template <bool Periodic>
void PairList::layer_pairs(const CellGrid& grid, int l0, int l1, std::size_t grains, const double* px,
                           const double* py, const double* pz, const double* rad, Buffer& out) const {
  std::size_t n = 0;
  const double skin = skin_;
  const CellGrid::Axis &layer_axis = grid.layers(), &row_axis = grid.rows(), &bin_axis = grid.bins();
  const std::vector<int>& cell_start = grid.starts();
  const int rows = row_axis.count, bins = bin_axis.count;
  // The reach beyond a grain's radius, with a margin for the rounding of the cells' bounds.
  const double beyond = skin + grid.r_max() + grid.reach_margin();
  if (kernel::native == kernel::Isa::portable && out.within.size() < grains) out.within.resize(grains);
  const kernel::Candidates cand{px, py, pz, rad, grain_index_.data(), out.within.data()};
  // A row's index, wrapped where the rows wrap; -1 beyond the grid.
  const auto row_at = [&](int r) { return r < 0 ? (row_axis.wrap ? r + rows : -1) : (r >= rows ? (row_axis.wrap ? r - rows : -1) : r); };
  for (int ca = l0; ca < l1; ++ca) {
    int up = ca + 1;
    if (up >= layer_axis.count) up = layer_axis.wrap ? up - layer_axis.count : -1;
    const double top = layer_axis.origin + (ca + 1) * layer_axis.width;  // of the layer, at which the next begins
    for (int cb = 0; cb < rows; ++cb) {
      const int row = (ca * rows + cb) * bins;
      const std::int32_t first = cell_start[row], last = cell_start[row + bins];
      if (first == last) continue;
      const double below = row_axis.origin + cb * row_axis.width, above = below + row_axis.width;  // the row's bounds
      const int next_row = row_at(cb + 1);
      for (std::int32_t i = first; i < last; ++i) {
        const CellGrid::Point g = grid.point(px[i], py[i], pz[i]);
        const double reach = rad[i] + beyond;
        const int lo = bin_axis.at(g.bin - reach), hi = bin_axis.at(g.bin + reach) + 1;
        std::pair<std::int32_t, std::int32_t> runs[5];
        int nr = 0;
        runs[nr++] = {i + 1, cell_start[row + hi]};
        const bool reach_up = g.row + reach >= above, reach_down = g.row - reach < below;
        if (next_row >= 0 && reach_up) {
          const int r = (ca * rows + next_row) * bins;
          runs[nr++] = {cell_start[r + lo], cell_start[r + hi]};
        }
        if (up >= 0 && g.layer + reach >= top)
          for (int d = -1; d <= 1; ++d) {
            const int cr = row_at(cb + d);
            if (cr < 0 || (d < 0 && !reach_down) || (d > 0 && !reach_up)) continue;
            const int r = (up * rows + cr) * bins;
            runs[nr++] = {cell_start[r + lo], cell_start[r + hi]};
          }
        std::size_t span = 0;
        for (int k = 0; k < nr; ++k) span += static_cast<std::size_t>(std::max(0, runs[k].second - runs[k].first));
        if (n + span + 4 > out.i.size()) {
          out.i.resize(2 * (n + span + 4));
          out.j.resize(out.i.size());
        }
        for (int k = 0; k < nr; ++k)
          if (runs[k].first < runs[k].second)
            n = kernel::append_within<kernel::native, Periodic>(
                i, px[i], py[i], pz[i], rad[i] + skin, cand, static_cast<std::size_t>(runs[k].first),
                static_cast<std::size_t>(runs[k].second), length_, out.i.data(), out.j.data(), n);
      }
    }
  }
  out.count = n;
}

void PairList::build(const Team& team, const CellGrid& grid, std::size_t grains, const double* px, const double* py,
                     const double* pz, const double* rad) {
  // Each thread finds the pairs of a contiguous range of layers that holds about an even share of the
  // grains, and the parts are joined in range order, so the list is the serial one for any number of
  // threads. (Ranges of an even number of layers are uneven where the bed lies to one side.)
  const int nz = grid.layers().count, t = team.t, nt = team.nt;
  const std::int64_t n = static_cast<std::int64_t>(grains);
  if (team.lead()) {
    if (grain_index_.size() != grains) {
      grain_index_.resize(grains);
      std::iota(grain_index_.begin(), grain_index_.end(), 0);
    }
    if (buffers_.size() < static_cast<std::size_t>(nt)) buffers_.resize(static_cast<std::size_t>(nt));
  }
  team.sync();
  // The first layer of thread u's range: the first that starts at or past its share of the grains.
  const auto first_layer = [&](int u) {
    if (u == 0) return 0;
    if (u == nt) return nz;
    int k = 0;
    while (k < nz && grid.layer_first(k) < n * u / nt) ++k;
    return k;
  };
  Buffer& mine = buffers_[static_cast<std::size_t>(t)];
  if (periodic_)
    layer_pairs<true>(grid, first_layer(t), first_layer(t + 1), grains, px, py, pz, rad, mine);
  else
    layer_pairs<false>(grid, first_layer(t), first_layer(t + 1), grains, px, py, pz, rad, mine);
  team.sync();
  std::size_t at = 0, total = 0;
  for (int u = 0; u < nt; ++u) {
    if (u == t) at = total;
    total += buffers_[static_cast<std::size_t>(u)].count;
  }
  if (team.lead()) {
    i_.resize(total);
    j_.resize(total);
  }
  team.sync();
  // Joined by the thread that found them, which is about the one whose blocks use them.
  std::copy_n(mine.i.begin(), mine.count, i_.begin() + static_cast<std::ptrdiff_t>(at));
  std::copy_n(mine.j.begin(), mine.count, j_.begin() + static_cast<std::ptrdiff_t>(at));
}

std::size_t PairList::wrap_to_end(std::int32_t first) {
  const std::size_t np = i_.size();
  const std::size_t tail = static_cast<std::size_t>(std::lower_bound(i_.begin(), i_.end(), first) - i_.begin());
  std::vector<std::int32_t> wrap_i, wrap_j;
  std::size_t kept = tail;
  for (std::size_t k = tail; k < np; ++k) {
    if (j_[k] < i_[k]) {
      wrap_i.push_back(i_[k]);
      wrap_j.push_back(j_[k]);
    } else {
      i_[kept] = i_[k];
      j_[kept] = j_[k];
      ++kept;
    }
  }
  std::copy(wrap_i.begin(), wrap_i.end(), i_.begin() + static_cast<std::ptrdiff_t>(kept));
  std::copy(wrap_j.begin(), wrap_j.end(), j_.begin() + static_cast<std::ptrdiff_t>(kept));
  return kept;
}

void PairList::reset_near(int blocks) {
  near_i_.resize(i_.size());
  near_j_.resize(i_.size());
  near_count_.assign(static_cast<std::size_t>(blocks), 0);
  near_stale_ = true;
}

}  // namespace drumseg::dem
