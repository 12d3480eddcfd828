// The cell grid and the pair list: the grains' cells and their sort (counting sort by layer, then
// row and bin, in parallel; the order that of one serial sort), the transverse layers' direction and
// place, and the half Verlet list built layer range by layer range (CpuBackend, dem/cpu_backend.hpp).
#include "dem/engine_parts.hpp"

#include "dem/walls.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace drumseg::dem {

int CpuBackend::GridAxis::at(double v) const {
  const int k = static_cast<int>(std::floor((v - origin) / width));
  return k < 0 ? 0 : (k >= count ? count - 1 : k);
}

int CpuBackend::cell_of(double x, double y, double z) const {
  const GridPoint g = grid_point(x, y, z);
  return (layer_.at(g.layer) * row_.count + row_.at(g.row)) * bin_.count + bin_.at(g.bin);
}

void CpuBackend::turn_to(const double* x, const double* y) {
  if (!transverse_) return;
  // Serial, so that the sums, and the order, are the same for any number of threads.
  double sx = 0, sy = 0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    sx += x[i];
    sy += y[i];
  }
  const double norm = std::hypot(sx, sy);
  turn_x_ = norm > 0 ? -sy / norm : 1.0;
  turn_y_ = norm > 0 ? sx / norm : 0.0;
}

void CpuBackend::place_layers(const double* x, const double* y) {
  if (!transverse_) return;
  // A layer starts where two threads' shares are to meet (plan_blocks cuts the blocks there): each
  // thread closes its own grains, but the second closes the first layer above the cut only once the
  // first thread's last block has run, each grain at the cost of its lines crossing between the
  // cores; so the first thread takes `meet_share` of that layer's grains more than half of them, in a
  // histogram of the grains across.
  constexpr int bins = 1024;
  const double radius = cfg_.drum_radius, width = layer_.width;
  const GridAxis across{bins, -radius, 2 * radius / bins, false};
  std::vector<std::int32_t> count(bins, 0);
  for (std::size_t i = 0; i < p_.size(); ++i) ++count[static_cast<std::size_t>(across.at(turn_x_ * x[i] + turn_y_ * y[i]))];
  // The first bin past `share` grains.
  const auto bin_at = [&](double share) {
    int k = 0;
    for (double below = 0; k < bins && below + count[k] <= share; ++k) below += count[k];
    return k;
  };
  const double n = static_cast<double>(p_.size());
  const int median = bin_at(0.5 * n), end = std::min(bins, median + static_cast<int>(width / across.width));
  const double first_layer = std::accumulate(count.begin() + median, count.begin() + end, 0.0);
  const double cut = across.origin + bin_at(0.5 * (n + meet_share * first_layer)) * across.width;
  const int before = static_cast<int>(std::ceil((cut + radius) / width));
  const int after = static_cast<int>(std::ceil((radius - cut) / width));
  layer_.origin = cut - before * width;
  meet_layer_ = before;
  layer_.count = std::max(1, before + after);
}

void CpuBackend::order_by_cell(const Team& team, const double* x, const double* y, const double* z) {
  const std::int64_t n = static_cast<std::int64_t>(p_.size());
  const int nt = team.nt;
  if (team.lead()) {
    turn_to(x, y);
    place_layers(x, y);
    cell_start_.resize(static_cast<std::size_t>(row_.count) * bin_.count * layer_.count + 1);
    cell_start_.back() = static_cast<int>(n);
    cell_id_.resize(p_.size());
    scratch_index_.resize(p_.size());
    by_layer_.resize(p_.size());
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
  order_by_cell(team, x, y, z);

  // Counting sort is stable: an already sorted state maps to itself (resume relies on it).
  // Each array is gathered into its own scratch array and swapped, so capacity is reused. By grain
  // range (thread_grains), not by array: split by array, half of every thread's grains would sit in
  // the other core's cache after every rebuild.
  const std::int32_t* order = scratch_index_.data();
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
void CpuBackend::layer_pairs(int l0, int l1, const double* px, const double* py, const double* pz,
                         PairBuffer& out) const {
  std::size_t n = 0;
  const double* rad = p_.radius.data();
  const double skin = cfg_.skin;
  const int rows = row_.count, bins = bin_.count;
  // The reach beyond a grain's radius, with a margin for the rounding of the cells' bounds.
  const double beyond = skin + r_max_ + reach_margin_;
  if (kernel::native == kernel::Isa::portable && out.within.size() < p_.size()) out.within.resize(p_.size());
  const kernel::Candidates cand{px, py, pz, rad, grain_index_.data(), out.within.data()};
  // A row's index, wrapped where the rows wrap; -1 beyond the grid.
  const auto row_at = [&](int r) { return r < 0 ? (row_.wrap ? r + rows : -1) : (r >= rows ? (row_.wrap ? r - rows : -1) : r); };
  for (int ca = l0; ca < l1; ++ca) {
    int up = ca + 1;
    if (up >= layer_.count) up = layer_.wrap ? up - layer_.count : -1;
    const double top = layer_.origin + (ca + 1) * layer_.width;  // of the layer, at which the next begins
    for (int cb = 0; cb < rows; ++cb) {
      const int row = (ca * rows + cb) * bins;
      const std::int32_t first = cell_start_[row], last = cell_start_[row + bins];
      if (first == last) continue;
      const double below = row_.origin + cb * row_.width, above = below + row_.width;  // the row's bounds
      const int next_row = row_at(cb + 1);
      for (std::int32_t i = first; i < last; ++i) {
        const GridPoint g = grid_point(px[i], py[i], pz[i]);
        const double reach = rad[i] + beyond;
        const int lo = bin_.at(g.bin - reach), hi = bin_.at(g.bin + reach) + 1;
        std::pair<std::int32_t, std::int32_t> runs[5];
        int nr = 0;
        runs[nr++] = {i + 1, cell_start_[row + hi]};
        const bool reach_up = g.row + reach >= above, reach_down = g.row - reach < below;
        if (next_row >= 0 && reach_up) {
          const int r = (ca * rows + next_row) * bins;
          runs[nr++] = {cell_start_[r + lo], cell_start_[r + hi]};
        }
        if (up >= 0 && g.layer + reach >= top)
          for (int d = -1; d <= 1; ++d) {
            const int cr = row_at(cb + d);
            if (cr < 0 || (d < 0 && !reach_down) || (d > 0 && !reach_up)) continue;
            const int r = (up * rows + cr) * bins;
            runs[nr++] = {cell_start_[r + lo], cell_start_[r + hi]};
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
                static_cast<std::size_t>(runs[k].second), cfg_.drum_length, out.i.data(), out.j.data(), n);
      }
    }
  }
  out.count = n;
}

void CpuBackend::build_pairs(const Team& team, const double* px, const double* py, const double* pz) {
  // Each thread finds the pairs of a contiguous range of layers that holds about an even share of the
  // grains, and the parts are joined in range order, so the list is the serial one for any number of
  // threads. (Ranges of an even number of layers are uneven where the bed lies to one side.)
  const int nz = layer_.count, t = team.t, nt = team.nt;
  const std::int64_t n = static_cast<std::int64_t>(p_.size());
  if (team.lead()) {
    if (grain_index_.size() != p_.size()) {
      grain_index_.resize(p_.size());
      std::iota(grain_index_.begin(), grain_index_.end(), 0);
    }
    if (layer_buffers_.size() < static_cast<std::size_t>(nt)) layer_buffers_.resize(static_cast<std::size_t>(nt));
  }
  team.sync();
  // The first layer of thread u's range: the first that starts at or past its share of the grains.
  const auto first_layer = [&](int u) {
    if (u == 0) return 0;
    if (u == nt) return nz;
    int k = 0;
    while (k < nz && layer_first(k) < n * u / nt) ++k;
    return k;
  };
  PairBuffer& mine = layer_buffers_[static_cast<std::size_t>(t)];
  if (cfg_.periodic)
    layer_pairs<true>(first_layer(t), first_layer(t + 1), px, py, pz, mine);
  else
    layer_pairs<false>(first_layer(t), first_layer(t + 1), px, py, pz, mine);
  team.sync();
  std::size_t at = 0, total = 0;
  for (int u = 0; u < nt; ++u) {
    if (u == t) at = total;
    total += layer_buffers_[static_cast<std::size_t>(u)].count;
  }
  if (team.lead()) {
    pair_i_.resize(total);
    pair_j_.resize(total);
  }
  team.sync();
  // Joined by the thread that found them, which is about the one whose blocks use them.
  std::copy_n(mine.i.begin(), mine.count, pair_i_.begin() + static_cast<std::ptrdiff_t>(at));
  std::copy_n(mine.j.begin(), mine.count, pair_j_.begin() + static_cast<std::ptrdiff_t>(at));
}

}  // namespace drumseg::dem
