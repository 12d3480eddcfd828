#include "dem/engine.hpp"

#include "dem/integrator.hpp"
#include "dem/walls.hpp"

#include <omp.h>

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <type_traits>

#if defined(__CLWB__)
#include <immintrin.h>
#endif

namespace drumseg::dem {

namespace {
// CPU time of the process, all threads (for rebuild_time()).
double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Below this many grains a parallel region costs more than it saves.
constexpr std::int64_t parallel_threshold = 1024;
// Nor in a drum of fewer cell layers: there the layers the threads' blocks share (and a periodic
// drum's two end layers) are most of the grains, and their records and slots cross between the cores
// at every step (bench/results/README.md, "Moved from the engine's comments").
constexpr int parallel_layers = 5;

// A barrier for the threads of a parallel region, which spins (and yields the core after a while,
// should there be more threads than cores). libgomp's barrier makes a futex system call each time,
// which costs several cache-line crossings between cores.
class SpinBarrier {
public:
  void wait(int threads) {
    const int generation = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == threads - 1) {
      arrived_.store(0, std::memory_order_relaxed);
      generation_.store(generation + 1, std::memory_order_release);
      return;
    }
    spin_until([&] { return generation_.load(std::memory_order_acquire) != generation; });
  }

  // Spins until ready() holds, then yields the core between tries after a while.
  template <class Ready>
  static void spin_until(Ready&& ready) {
    for (int spins = 0; !ready(); ++spins) {
      if (spins < 1024) {
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
      } else
        std::this_thread::yield();
    }
  }

private:
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<int> generation_{0};
};

// The grains [first, second) of the calling thread inside a parallel region. The per-grain passes
// of the rebuild and the first drift split the grains this way (the step's own pass closes those
// its thread's blocks reach, about the same), so each thread keeps working the grains it last
// wrote, in its own core's cache. (The pair blocks are shared out by the same split of the pair list.)
struct GrainRange {
  std::int64_t first, second;
};
inline GrainRange thread_grains(std::int64_t n) {
  const std::int64_t nt = omp_get_num_threads(), t = omp_get_thread_num();
  return {n * t / nt, n * (t + 1) / nt};
}

// The near list's skin as a fraction of the list's. The cost of a step's filter goes as the
// near list's pairs plus the list's pairs over the steps between refreshes; this fraction
// about minimises the sum in the run B/C drum (bench/results/README.md).
constexpr double near_skin_fraction = 0.2;

int block_count_for(int layers, bool periodic) {
  // A block's buffer spans its pairs' grains and about one cell layer beyond (their forward
  // neighbours): below two layers a block, the buffers overlap so much that adding them up costs
  // more than the blocks save. An even number of at least 4 blocks of pairs between neighbours, so
  // that two threads get even shares, and for a periodic axis one more of the pairs that wrap.
  return std::max(4, std::min(force_blocks - 1, layers / 2) / 2 * 2) + (periodic ? 1 : 0);
}

// The share of the meeting layer's grains (the second thread's first, which it closes once the
// first thread's last block has run) that the first thread takes beyond half of all grains: the
// closing of those grains costs the second thread more when the lines between the cores are slow,
// and this share sits between the best shares of the host's two line states (bench/results/README.md).
constexpr double meet_share = 0.5;

// From this many grains on, the pair loop prefetches. Its records then outgrow the last-level cache
// (~0.7 kB a grain) and the hardware prefetchers lose track of the streams it reads (i and j in the
// positions, motions and slots). Below, the prefetches cost more than they save
// (bench/results/README.md).
constexpr std::size_t prefetch_grains = 100000;
// Bins in x to a row's depth: a grain's candidates in a row are the bins within its reach, instead of
// the three cells about its own.
constexpr int x_bins = 8;
// Grains closed at a time (forces_and_close): their sums, 6 x 8 bytes a grain, stay in L1.
constexpr std::int64_t close_piece = 256;
// Slots between two block buffers, or two rings: a page (4 KiB). A core's hardware prefetchers
// stop at a page's end, so they then do not run on from one buffer into the next, which another core
// may be adding into or reading.
constexpr std::size_t buffer_gap = 4096 / sizeof(kernel::Slot);

// The cache lines of grains [from, to) in the pair loop's positions, motions and slots (grain g at
// (g + o) & mask), fetched into L2 ahead of the filter and the force kernel, whose first pass fetches
// a group's motions and slots into L1. Inlined: as a function of its own, GCC found it free of
// effects (prefetches are) and dropped its calls.
[[gnu::always_inline]] inline void prefetch_lines(const kernel::Position* pos, const kernel::Motion* mot,
                                                  const kernel::Slot* slots, std::ptrdiff_t o, std::ptrdiff_t mask,
                                                  std::int32_t from, std::int32_t to) {
  for (std::int32_t g = from; g < to; ++g) {
    if (g % 2 == 0) __builtin_prefetch(pos + g, 0, 2);
    __builtin_prefetch(mot + g, 0, 2);
    __builtin_prefetch(slots + ((g + o) & mask), 0, 2);
  }
}
}  // namespace

// Writes the cache lines of [begin, end) back to memory, keeping them cached, clean (a hint, where
// the machine has the instruction): for the records of the grains a thread closes at the end of a
// step, which another thread's first block reads in the next while this thread's first block reads
// them too. On this host a line that one core has modified moves whole to the other core that reads
// it, and back at this core's next read; a clean line is copied to both (bench/cores.cpp's `reread`
// rows).
template <class T>
void write_back([[maybe_unused]] const T* begin, [[maybe_unused]] const T* end) {
#if defined(__CLWB__)
  const auto line = [](const void* p) { return reinterpret_cast<std::uintptr_t>(p) & ~std::uintptr_t{63}; };
  for (std::uintptr_t a = line(begin); a < reinterpret_cast<std::uintptr_t>(end); a += 64)
    _mm_clwb(reinterpret_cast<void*>(a));
#endif
}

// The threads of the parallel region a rebuild runs in, all of which call its phases: each phase
// splits its work by thread, and waits at sync() where the next part reads what other threads wrote.
// One region with spinning barriers for a rebuild: starting and ending a region, and libgomp's
// barriers, cost more than a spinning barrier.
struct Engine::Team {
  int t, nt;
  SpinBarrier& barrier;
  bool lead() const { return t == 0; }
  void sync() const {
    if (nt > 1) barrier.wait(nt);
  }
};

template <class Phases>
void Engine::in_team(Phases&& phases) {
  SpinBarrier barrier;
#pragma omp parallel if (parallel())
  {
    const Team team{omp_get_thread_num(), omp_get_num_threads(), barrier};
    phases(team);
  }
}

void Particles::resize(std::size_t n) {
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &radius,
                  &inv_mass, &inv_inertia})
    v->resize(n, 0.0);
  species.resize(n, small);
  id.resize(n, 0);
  label.resize(n, 0);
}

Engine::Engine(EngineConfig config) : cfg_(std::move(config)) {
  r_max_ = std::max(cfg_.species.radius[small], cfg_.species.radius[large]);
  const double reach = 2 * r_max_ + cfg_.skin;
  const double width = 2 * cfg_.drum_radius;
  const int across = std::max(1, static_cast<int>(width / reach));
  const int along = std::max(1, static_cast<int>(cfg_.drum_length / reach));
  if (cfg_.periodic && along < 3)
    throw std::invalid_argument("drum.length: a periodic drum must be at least 3 neighbour cells (" +
                                std::to_string(3 * reach) + " m) long");
  // Where the threads' shares meet, their grains are closed after a barrier: about one cell layer
  // of grains at each meeting. Axial shares meet at one cross-section (two in a periodic drum), with
  // 1 / along of the grains each; transverse shares at one plane through the axis, whose layer in the
  // middle of the bed holds about 2 / across (a bed about half the drum's depth).
  using Order = EngineConfig::GridOrder;
  transverse_ = cfg_.order == Order::transverse ||
                (cfg_.order == Order::automatic && along * (cfg_.periodic ? 1 : 2) < across);
  const GridAxis cross{across, -cfg_.drum_radius, width / across, false};
  const GridAxis axial{along, 0.0, cfg_.drum_length / along, cfg_.periodic};
  layer_ = transverse_ ? cross : axial;
  row_ = transverse_ ? axial : cross;
  bin_ = {across * x_bins, -cfg_.drum_radius, width / (across * x_bins), false};
  reach_margin_ = 1e-9 * cross.width;
  near_skin_ = near_skin_fraction * cfg_.skin;
  const std::int32_t w = cfg_.ring_slots;
  if (w != 0 && (w < 64 || w > (1 << 24) || (w & (w - 1)) != 0))
    throw std::invalid_argument("ring_slots: " + std::to_string(w) + " is neither 0 nor a power of two from 64 to 2^24");
  if (!(cfg_.measure_ahead >= 0) || !std::isfinite(cfg_.measure_ahead))
    throw std::invalid_argument("measure_ahead: " + std::to_string(cfg_.measure_ahead) + " is not a number >= 0");
  drift_rounding_ = 2 * std::numeric_limits<double>::epsilon() *
                    (std::max(cfg_.drum_radius, cfg_.drum_length) + cfg_.skin);
}

int Engine::threads() const { return omp_get_max_threads(); }

bool Engine::parallel() const {
  return static_cast<std::int64_t>(p_.size()) >= parallel_threshold && layer_.count >= parallel_layers;
}

void Engine::add(Species s, double x, double y, double z, std::int64_t id) {
  const std::size_t i = p_.size();
  p_.resize(i + 1);
  p_.x[i] = x;
  p_.y[i] = y;
  p_.z[i] = z;
  p_.species[i] = s;
  p_.id[i] = id;
  p_.radius[i] = cfg_.species.radius[s];
  p_.inv_mass[i] = cfg_.species.inv_mass(s);
  p_.inv_inertia[i] = cfg_.species.inv_inertia(s);
  force_rebuild_ = true;
}

int Engine::GridAxis::at(double v) const {
  const int k = static_cast<int>(std::floor((v - origin) / width));
  return k < 0 ? 0 : (k >= count ? count - 1 : k);
}

int Engine::cell_of(double x, double y, double z) const {
  const GridPoint g = grid_point(x, y, z);
  return (layer_.at(g.layer) * row_.count + row_.at(g.row)) * bin_.count + bin_.at(g.bin);
}

void Engine::turn_to(const double* x, const double* y) {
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

void Engine::place_layers(const double* x, const double* y) {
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

void Engine::order_by_cell(const Team& team, const double* x, const double* y, const double* z) {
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

void Engine::sort_by_cell(const Team& team, bool columns) {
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
void Engine::layer_pairs(int l0, int l1, const double* px, const double* py, const double* pz,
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

void Engine::build_pairs(const Team& team, const double* px, const double* py, const double* pz) {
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

void Engine::plan_blocks(const Team& team) {
  team.sync();  // the list, and the reference positions, whole
  const std::size_t np = pair_i_.size();
  if (team.lead()) cut_blocks();
  team.sync();
  // The grain ranges of each block's i and j, in parallel (a pass over the list); the windows
  // then follow one another in block order.
  const int block_count = static_cast<int>(blocks_.size());
  for (int b = block_count * team.t / team.nt; b < block_count * (team.t + 1) / team.nt; ++b) {
    const std::int32_t n = static_cast<std::int32_t>(p_.size());
    Span sp{n, 0, n, 0, 0, 0};
    for (std::size_t k = blocks_[b].pair_begin; k < blocks_[b].pair_end; ++k) {
      sp.lo_i = std::min(sp.lo_i, pair_i_[k]);
      sp.hi_i = std::max(sp.hi_i, pair_i_[k] + 1);
      sp.lo_j = std::min(sp.lo_j, pair_j_[k]);
      sp.hi_j = std::max(sp.hi_j, pair_j_[k] + 1);
      sp.ahead = std::max(sp.ahead, pair_j_[k] - pair_i_[k]);
      sp.behind = std::max(sp.behind, pair_i_[k] - pair_j_[k]);
    }
    spans_[b] = sp;
  }
  team.sync();
  if (!team.lead()) return;
  std::size_t offset = 0;
  const auto window = [&](std::int32_t lo, std::int32_t hi) {
    if (hi <= lo) lo = hi = 0;
    const Window w{lo, hi, offset};
    offset += static_cast<std::size_t>(hi - lo) + buffer_gap;
    return w;
  };
  for (int b = 0; b < block_count; ++b) {
    Block& blk = blocks_[b];
    const Span& sp = spans_[b];
    // Two windows where the i and the j are apart (the wrapping pairs): one buffer over both
    // would span every grain in between and cost a pass over all of them at every step.
    blk.split = sp.hi_j <= sp.lo_i;
    blk.ahead = sp.ahead;
    blk.behind = blk.split ? 0 : sp.behind;
    if (blk.split) {
      blk.own = window(sp.lo_i, sp.hi_i);
      blk.other = window(sp.lo_j, sp.hi_j);
    } else {
      blk.own = blk.other = window(std::min(sp.lo_i, sp.lo_j), std::max(sp.hi_i, sp.hi_j));
    }
  }
  // Every step leaves the slots zero, so only slots new to the vector need zeroing (resize does
  // that); zeroing all of them here was a serial pass over ~1.5 slots per grain at every rebuild.
  slots_.resize(offset);
  near_i_.resize(np);
  near_j_.resize(np);
  near_count_.assign(block_count, 0);
  near_stale_ = true;
  block_contacts_.assign(block_count, 0);
  block_overlap_.assign(block_count, 0.0);
  plan_rim();
}

void Engine::cut_blocks() {
  // Pairs that wrap around periodic layers touch both ends of the particle order; they go to a last
  // block of their own so the other blocks keep compact buffer ranges. (Pairs that wrap around
  // periodic rows stay in their layer, and in their blocks.)
  const std::size_t np = pair_i_.size();
  std::size_t regular = np;
  if (layer_.wrap) {
    // Only the last layer's grains reach a layer wrapped to z = 0 (their j then sit before them):
    // the list's tail from its first such i is split, the rest of it left where it is (a serial
    // pass over the whole list would be a serial share of every rebuild).
    const std::int32_t last_layer = layer_first(layer_.count - 1);
    const std::size_t tail =
        static_cast<std::size_t>(std::lower_bound(pair_i_.begin(), pair_i_.end(), last_layer) - pair_i_.begin());
    std::vector<std::int32_t> wrap_i, wrap_j;
    std::size_t kept = tail;
    for (std::size_t k = tail; k < np; ++k) {
      if (pair_j_[k] < pair_i_[k]) {
        wrap_i.push_back(pair_i_[k]);
        wrap_j.push_back(pair_j_[k]);
      } else {
        pair_i_[kept] = pair_i_[k];
        pair_j_[kept] = pair_j_[k];
        ++kept;
      }
    }
    std::copy(wrap_i.begin(), wrap_i.end(), pair_i_.begin() + static_cast<std::ptrdiff_t>(kept));
    std::copy(wrap_j.begin(), wrap_j.end(), pair_j_.begin() + static_cast<std::ptrdiff_t>(kept));
    regular = kept;
  }
  // Transverse layers hold ~8 times a run B layer's grains: blocks of two layers have windows of too
  // many slots a grain, so they count half their layers.
  const int block_count = block_count_for(transverse_ ? layer_.count / 2 : layer_.count, layer_.wrap);
  const int nblocks = block_count - (layer_.wrap ? 1 : 0);
  blocks_.assign(block_count, Block{});
  spans_.resize(static_cast<std::size_t>(block_count));
  std::vector<std::size_t> cut(static_cast<std::size_t>(nblocks) + 1);
  for (int b = 0; b <= nblocks; ++b) cut[b] = regular * b / nblocks;
  if (transverse_) {
    // A transverse layer holds the bed's whole depth and length (~250 of 2,000 grains), and a block's
    // pairs reach the layer after its last. The middle cut is the start of the layer where
    // place_layers put two threads' meeting, the others the layer starts nearest to even shares of
    // the pairs on either side of it: the next thread's first layer is then all that a thread's last
    // block reaches of its grains (2,000 grains on 2 threads: 255 grains where the threads meet,
    // against 509 cut evenly).
    std::vector<std::size_t> starts(static_cast<std::size_t>(layer_.count));
    for (int k = 0; k < layer_.count; ++k)
      starts[k] = static_cast<std::size_t>(
          std::lower_bound(pair_i_.begin(), pair_i_.begin() + static_cast<std::ptrdiff_t>(regular), layer_first(k)) -
          pair_i_.begin());
    const int mid = nblocks / 2;
    cut[mid] = starts[static_cast<std::size_t>(std::clamp(meet_layer_, 0, layer_.count - 1))];
    for (int b = 1; b < mid; ++b) cut[b] = cut[mid] * b / mid;
    for (int b = mid + 1; b < nblocks; ++b) cut[b] = cut[mid] + (regular - cut[mid]) * (b - mid) / (nblocks - mid);
    for (int b = 1; b < nblocks; ++b) {
      if (b == mid) continue;
      const auto above = std::lower_bound(starts.begin(), starts.end(), cut[b]);
      const std::size_t hi = above == starts.end() ? regular : *above, lo = above == starts.begin() ? 0 : above[-1];
      cut[b] = cut[b] - lo <= hi - cut[b] ? lo : hi;
    }
  }
  for (int b = 0; b < nblocks; ++b) {
    blocks_[b].pair_begin = cut[b];
    blocks_[b].pair_end = cut[b + 1];
  }
  if (layer_.wrap) {
    blocks_.back().pair_begin = regular;
    blocks_.back().pair_end = np;
  }
}

void Engine::plan_rim() {
  // A grain moves less than half a skin before the next build: it cannot reach the cylinder if its
  // distance from the axis at this build, plus that and its radius, is inside it (with a margin for
  // the rounding).
  const double limit = cfg_.drum_radius * (1 - 1e-9) - 0.5 * cfg_.skin;
  const std::int32_t n = static_cast<std::int32_t>(p_.size());
  const double *x = ref_x_.data(), *y = ref_y_.data(), *r = p_.radius.data();
  rim_.clear();
  for (std::int32_t g = 0; g < n; ++g) {
    const double inside = limit - r[g];  // the largest distance from the axis not at the rim
    if (inside <= 0 || x[g] * x[g] + y[g] * y[g] >= inside * inside) rim_.push_back(g);
  }
}

void Engine::rebuild() { rebuild(true); }

void Engine::rebuild_from_records() { rebuild(false); }

void Engine::rebuild(bool columns) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = process_cpu_seconds();
  in_team([&](const Team& team) {
    sort_by_cell(team, columns);
    if (columns) pack_all(team);
    build_lists(team);
  });
  force_rebuild_ = false;
  ++rebuilds_;
  rebuild_time_.wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rebuild_time_.cpu += process_cpu_seconds() - c0;
}

void Engine::build_lists(const Team& team) {
  build_pairs(team, p_.x.data(), p_.y.data(), p_.z.data());
  set_reference(team, p_.x.data(), p_.y.data(), p_.z.data());
  plan_blocks(team);
}

bool Engine::restore(Particles p, std::vector<double> ref_x, std::vector<double> ref_y,
                     std::vector<double> ref_z, std::int64_t step) {
  const std::size_t n = p.size();
  if (ref_x.size() != n || ref_y.size() != n || ref_z.size() != n)
    throw std::invalid_argument("checkpoint: reference positions do not match the particle count");
  p_ = std::move(p);
  ref_x_ = std::move(ref_x);
  ref_y_ = std::move(ref_y);
  ref_z_ = std::move(ref_z);
  in_team([&](const Team& team) { order_by_cell(team, ref_x_.data(), ref_y_.data(), ref_z_.data()); });
  step_ = step;
  if (!std::is_sorted(cell_id_.begin(), cell_id_.end())) {
    rebuild();
    return false;
  }
  in_team([&](const Team& team) {
    pack_all(team);
    build_pairs(team, ref_x_.data(), ref_y_.data(), ref_z_.data());
    plan_blocks(team);
  });
  force_rebuild_ = false;
  return true;
}

namespace {

// The grain's arrays as unaliased pointers, so that the per-grain loops vectorise.
struct GrainArrays {
  const double* __restrict x;
  const double* __restrict y;
  const double* __restrict z;
  double* __restrict vx;
  double* __restrict vy;
  double* __restrict vz;
  double* __restrict wx;
  double* __restrict wy;
  double* __restrict wz;
  double* __restrict fx;
  double* __restrict fy;
  double* __restrict fz;
  double* __restrict tx;
  double* __restrict ty;
  double* __restrict tz;
  const double* __restrict radius;
  const double* __restrict inv_mass;
  const double* __restrict inv_inertia;
};

GrainArrays arrays_of(Particles& p) {
  return {p.x.data(),  p.y.data(),  p.z.data(),  p.vx.data(), p.vy.data(),     p.vz.data(),
          p.wx.data(), p.wy.data(), p.wz.data(), p.fx.data(), p.fy.data(),     p.fz.data(),
          p.tx.data(), p.ty.data(), p.tz.data(), p.radius.data(), p.inv_mass.data(), p.inv_inertia.data()};
}

#pragma omp declare simd uniform(a, h) linear(i : 1)
inline void half_kick(const GrainArrays& a, std::int64_t i, double h) {
  verlet::half_kick(a.vx[i], a.vy[i], a.vz[i], h, a.inv_mass[i], a.fx[i], a.fy[i], a.fz[i]);
  verlet::half_kick(a.wx[i], a.wy[i], a.wz[i], h, a.inv_inertia[i], a.tx[i], a.ty[i], a.tz[i]);
}


// The walls of one drum (dem/walls.hpp) and the grains' species' values, what the per-grain loop
// needs by value.
struct Walls {
  Cylinder cylinder;
  Cap<-1> low;
  Cap<1> high;
  // A grain's weight, from 1 / (1 / m), the grains' inverse masses, as the force sums always had it.
  Vec3 weight[species_count];
  // A grain's inverse mass and inertia, the values of Particles (Engine::add): told by its species
  // in the steps, they are not a stream from memory (2e5 grains: 16 bytes a grain and step).
  double inv_mass[species_count], inv_inertia[species_count];
};

Walls walls_of(const EngineConfig& cfg, double omega) {
  const auto weight = [&](Species s) {
    const double m = 1.0 / (1.0 / cfg.species.mass[s]);
    return Vec3{m * cfg.gravity.x, m * cfg.gravity.y, m * cfg.gravity.z};
  };
  // Without caps the cap terms are evaluated against walls no grain can reach (finite, so that
  // the masked force is an exact zero, not 0 x inf).
  const WallCoefficients cap{{cfg.table.cap[small], cfg.table.cap[large]}};
  const double cap_omega = cfg.caps_rotate ? omega : 0.0;
  return {{{{cfg.table.cylinder[small], cfg.table.cylinder[large]}}, cfg.drum_radius, omega},
          {cap, cfg.periodic ? -1e30 : 0.0, cap_omega},
          {cap, cfg.periodic ? 1e30 : cfg.drum_length, cap_omega},
          {weight(small), weight(large)},
          {cfg.species.inv_mass(small), cfg.species.inv_mass(large)},
          {cfg.species.inv_inertia(small), cfg.species.inv_inertia(large)}};
}

struct WallTally {
  std::int64_t contacts = 0;
  double max_overlap = 0;
};

// Gravity alone, the start of every force sum, for grains [0, count) of species `species` (as the
// records hold it) into the sums.
void gravity_sums(const double* __restrict species, const Walls& w, const kernel::SumColumns s, std::int64_t count) {
  double *__restrict fx = s.fx, *__restrict fy = s.fy, *__restrict fz = s.fz;
  double *__restrict tx = s.tx, *__restrict ty = s.ty, *__restrict tz = s.tz;
  const Vec3 ws = w.weight[small], wl = w.weight[large];
#pragma omp simd
  for (std::int64_t k = 0; k < count; ++k) {
    const bool is_large = species[k] > 0;
    fx[k] = is_large ? wl.x : ws.x;
    fy[k] = is_large ? wl.y : ws.y;
    fz[k] = is_large ? wl.z : ws.z;
    tx[k] = 0;
    ty[k] = 0;
    tz[k] = 0;
  }
}

// A piece of grains unpacked from the records, the per-grain pass's columns: it reads and writes
// them in L1, and the records are written back from them after a drift. The structure of arrays
// had been a second copy of the state, streamed in and out at every step (2e5 grains: from memory).
struct Piece {
  alignas(64) double x[close_piece], y[close_piece], z[close_piece], r[close_piece];
  alignas(64) double vx[close_piece], vy[close_piece], vz[close_piece];
  alignas(64) double wx[close_piece], wy[close_piece], wz[close_piece], s[close_piece];
  kernel::FieldColumns columns() { return {x, y, z, r, vx, vy, vz, wx, wy, wz, s}; }
};

// A piece's grains at the rim (Engine::plan_rim), gathered: positions, radii and motions in, the
// cylinder's force and torque out.
struct Rim {
  alignas(64) double x[close_piece], y[close_piece], r[close_piece], s[close_piece];
  alignas(64) double vx[close_piece], vy[close_piece], vz[close_piece];
  alignas(64) double wx[close_piece], wy[close_piece], wz[close_piece];
  alignas(64) double fx[close_piece], fy[close_piece], fz[close_piece];
  alignas(64) double tx[close_piece], ty[close_piece], tz[close_piece];
};

// The cylinder's force on the rim's grains [0, count), in a loop of its own over them alone: inside
// the per-grain pass, the chain of its two square roots and three divisions left the core unable to
// hold the next grains' work while it waited. Gathered, so that the loop vectorises (over the
// grains' indices it does not). The caps' terms follow in the pass.
WallTally add_cylinder(Rim& q, const Walls w, std::int64_t count) {
  std::int64_t contacts = 0;
  double max_overlap = 0;
  const Cylinder cyl = w.cylinder;
#pragma omp simd reduction(+ : contacts) reduction(max : max_overlap)
  for (std::int64_t m = 0; m < count; ++m) {
    const double r = q.r[m];
    const WallContact k = cyl.contact(q.x[m], q.y[m], 0.0, r);
    const double overlap = k.delta;
    const WallForce c = wall_force(cyl.coefficients(q.s[m] > 0), k, r, q.vx[m], q.vy[m], q.vz[m], q.wx[m], q.wy[m], q.wz[m]);
    q.fx[m] = c.fx;
    q.fy[m] = c.fy;
    q.fz[m] = c.fz;
    q.tx[m] = c.tx;
    q.ty[m] = c.ty;
    q.tz[m] = c.tz;
    contacts += overlap > 0;
    max_overlap = std::max(max_overlap, overlap / r);
  }
  return {contacts, max_overlap};
}

// The cylinder's force on grains g[0, count), all in the piece that starts at grain i0, added into
// their sums s (grain i at i - i0).
WallTally add_cylinder(const Piece& c, const kernel::SumColumns s, const Walls w, const std::int32_t* g,
                       std::int64_t count, std::int64_t i0, Rim& q) {
  for (std::int64_t m = 0; m < count; ++m) {
    const std::int64_t k = g[m] - i0;
    q.x[m] = c.x[k];
    q.y[m] = c.y[k];
    q.r[m] = c.r[k];
    q.s[m] = c.s[k];
    q.vx[m] = c.vx[k];
    q.vy[m] = c.vy[k];
    q.vz[m] = c.vz[k];
    q.wx[m] = c.wx[k];
    q.wy[m] = c.wy[k];
    q.wz[m] = c.wz[k];
  }
  const WallTally t = add_cylinder(q, w, count);
  for (std::int64_t m = 0; m < count; ++m) {
    const std::int64_t k = g[m] - i0;
    s.fx[k] += q.fx[m];
    s.fy[k] += q.fy[m];
    s.fz[k] += q.fz[m];
    s.tx[k] += q.tx[m];
    s.ty[k] += q.ty[m];
    s.tz[k] += q.tz[m];
  }
  return t;
}

struct Travel {
  double max_d2;  // largest squared displacement since the last list build
  double max_v2;  // largest squared speed of the drift
};

struct Closed {
  WallTally walls;
  Travel travel;
};

// The reference positions of a piece's grains, and where its forces go (grain i0 + k at k).
struct PieceGrains {
  const double* __restrict rx;
  const double* __restrict ry;
  const double* __restrict rz;
  kernel::SumColumns f;
};

// Grains [k0, k1) of a piece once gravity, the pairs' and the cylinder's forces are summed into s:
// the caps' forces are added, in a pass over every grain (branch-free: away from a cap they are
// exact zeros) that costs less than one over the few near the caps, whose scattered loads and
// stores it has to gather. Then Kick applies the closing half kick, and Drift (with Kick) the next
// step's opening half kick and drift, in the piece's columns; without Drift the forces are stored
// in g.f. Measure: the drift measures the displacements from the build's positions (else max_d2 is
// 0). Caps: whether a cap can reach these grains (end layers of the last build); elsewhere the cap
// terms are left out. A function of its own, everything by value, so that the loop vectorises
// (inside the parallel region the shared captures defeat the vectoriser).
template <bool Kick, bool Drift, bool Caps, bool Measure>
Closed close_range(const kernel::FieldColumns c, const kernel::SumColumns s, const PieceGrains g, const Walls w,
                   double h, double step, std::int64_t k0, std::int64_t k1) {
  double *__restrict x = c.x, *__restrict y = c.y, *__restrict z = c.z;
  const double* __restrict rad = c.r;
  const double* __restrict species = c.s;
  double *__restrict cvx = c.vx, *__restrict cvy = c.vy, *__restrict cvz = c.vz;
  double *__restrict cwx = c.wx, *__restrict cwy = c.wy, *__restrict cwz = c.wz;
  const double *__restrict sfx = s.fx, *__restrict sfy = s.fy, *__restrict sfz = s.fz;
  const double *__restrict stx = s.tx, *__restrict sty = s.ty, *__restrict stz = s.tz;
  double *__restrict ofx = g.f.fx, *__restrict ofy = g.f.fy, *__restrict ofz = g.f.fz;
  double *__restrict otx = g.f.tx, *__restrict oty = g.f.ty, *__restrict otz = g.f.tz;
  std::int64_t contacts = 0;
  double max_overlap = 0, max_d2 = 0, max_v2 = 0;
#pragma omp simd reduction(+ : contacts) reduction(max : max_overlap, max_d2, max_v2)
  for (std::int64_t k = k0; k < k1; ++k) {
    const double xi = x[k], yi = y[k], zi = z[k], r = rad[k];
    const double vx = cvx[k], vy = cvy[k], vz = cvz[k], wx = cwx[k], wy = cwy[k], wz = cwz[k];
    WallForce cf{0, 0, 0, 0, 0, 0};
    // Where no cap can reach the grain there is no overlap, and no division for it.
    if constexpr (Caps) {
      const bool large = species[k] > 0;
      const WallContact at_lo = w.low.contact(xi, yi, zi, r), at_hi = w.high.contact(xi, yi, zi, r);
      const double gap_lo = at_lo.delta, gap_hi = at_hi.delta;
      const WallForce lo = wall_force(w.low.coefficients(large), at_lo, r, vx, vy, vz, wx, wy, wz);
      const WallForce hi = wall_force(w.high.coefficients(large), at_hi, r, vx, vy, vz, wx, wy, wz);
      cf = {lo.fx + hi.fx, lo.fy + hi.fy, lo.fz + hi.fz, lo.tx + hi.tx, lo.ty + hi.ty, lo.tz + hi.tz};
      contacts += (gap_lo > 0) + (gap_hi > 0);
      const double overlap = std::max(gap_lo, gap_hi);
      max_overlap = std::max(max_overlap, (overlap > 0 ? overlap : 0.0) / r);
    }
    const double fx = sfx[k] + cf.fx, fy = sfy[k] + cf.fy, fz = sfz[k] + cf.fz;
    const double tx = stx[k] + cf.tx, ty = sty[k] + cf.ty, tz = stz[k] + cf.tz;
    double ux = vx, uy = vy, uz = vz, sx = wx, sy = wy, sz = wz;
    if constexpr (Kick) {
      const bool is_large = species[k] > 0;
      const double im = is_large ? w.inv_mass[large] : w.inv_mass[small];
      const double ii = is_large ? w.inv_inertia[large] : w.inv_inertia[small];
      // The closing half kick, and with Drift the next step's opening one: the forces are the same.
      verlet::half_kick(ux, uy, uz, h, im, fx, fy, fz);
      verlet::half_kick(sx, sy, sz, h, ii, tx, ty, tz);
      if constexpr (Drift) {
        verlet::half_kick(ux, uy, uz, h, im, fx, fy, fz);
        verlet::half_kick(sx, sy, sz, h, ii, tx, ty, tz);
      }
      cvx[k] = ux;
      cvy[k] = uy;
      cvz[k] = uz;
      cwx[k] = sx;
      cwy[k] = sy;
      cwz[k] = sz;
    }
    if constexpr (Drift) {
      const double nx = verlet::drift(xi, step, ux), ny = verlet::drift(yi, step, uy), nz = verlet::drift(zi, step, uz);
      x[k] = nx;
      y[k] = ny;
      z[k] = nz;
      if constexpr (Measure) {
        const double dx = nx - g.rx[k], dy = ny - g.ry[k], dz = nz - g.rz[k];
        max_d2 = std::max(max_d2, dx * dx + dy * dy + dz * dz);
      }
      max_v2 = std::max(max_v2, ux * ux + uy * uy + uz * uz);
    } else {
      ofx[k] = fx;
      ofy[k] = fy;
      ofz[k] = fz;
      otx[k] = tx;
      oty[k] = ty;
      otz[k] = tz;
    }
  }
  return {{contacts, max_overlap}, {max_d2, max_v2}};
}

// The opening half kick and drift of grains [i0, i1) at the start of a run of steps.
Travel kick_drift_range(const GrainArrays a, double* __restrict x, double* __restrict y, double* __restrict z,
                        const double* __restrict rx, const double* __restrict ry, const double* __restrict rz,
                        double h, double step, std::int64_t i0, std::int64_t i1) {
  double max_d2 = 0, max_v2 = 0;
#pragma omp simd reduction(max : max_d2, max_v2)
  for (std::int64_t i = i0; i < i1; ++i) {
    half_kick(a, i, h);
    x[i] = verlet::drift(x[i], step, a.vx[i]);
    y[i] = verlet::drift(y[i], step, a.vy[i]);
    z[i] = verlet::drift(z[i], step, a.vz[i]);
    const double dx = x[i] - rx[i], dy = y[i] - ry[i], dz = z[i] - rz[i];
    max_d2 = std::max(max_d2, dx * dx + dy * dy + dz * dz);
    max_v2 = std::max(max_v2, a.vx[i] * a.vx[i] + a.vy[i] * a.vy[i] + a.vz[i] * a.vz[i]);
  }
  return {max_d2, max_v2};
}

}  // namespace

// One block of the pair list.
template <bool Periodic, class Reach, class ChunkDone>
void Engine::block_forces(int b, const SlotMap& map, const kernel::PairLaw& law, bool refresh_near, Reach&& reach,
                          ChunkDone&& chunk_done) {
  constexpr kernel::Isa isa = kernel::native;
  const kernel::Position* pos = pos_.data();
  const kernel::Motion* mot = mot_.data();
  const Block& blk = blocks_[b];
  // The near pairs of the block's list, when they are due; then the touching pairs of those. Both
  // keep list order, so the touching pairs do not depend on when the near list was refreshed.
  std::int32_t* near_i = near_i_.data() + blk.pair_begin;
  std::int32_t* near_j = near_j_.data() + blk.pair_begin;
  const std::ptrdiff_t oi = map.oi, oj = map.oj, mask = map.mask;
  kernel::Slot* slots = map.slots;
  // Pairs in chunks, each prefetched ahead on large drums. The pairs' j lie past their i (a forward
  // half list) by at most blk.ahead, so the grains that the chunks up to [c0, c0 + chunk) reach end
  // at its last i plus that; grains [blk.own.lo, fetched) are prefetched. For the same reason no
  // later pair reads a grain below the next chunk's first i, less blk.behind where rows wrap.
  const bool prefetch = p_.size() >= prefetch_grains && !blk.split;
  struct Ahead {
    std::int32_t fetched, ahead;
    // The grains [from, to) to fetch before the chunk that precedes [c0, c0 + chunk) of n pairs (of these i).
    std::pair<std::int32_t, std::int32_t> next(const std::int32_t* i, std::size_t c0, std::size_t chunk, std::size_t n) {
      const std::int32_t from = fetched;
      fetched = std::max(fetched, i[std::min(n, c0 + 2 * chunk) - 1] + ahead + 1);
      return {from, fetched};
    }
  };
  // The near list's refresh (every few steps): the list in chunks, its positions prefetched.
  if (refresh_near) {
    const std::int32_t* in_i = pair_i_.data() + blk.pair_begin;
    const std::int32_t* in_j = pair_j_.data() + blk.pair_begin;
    const std::size_t count = blk.pair_end - blk.pair_begin;
    constexpr std::size_t chunk = 1024;
    Ahead ahead{blk.own.lo, blk.ahead};
    std::size_t kept = 0;
    for (std::size_t c0 = 0; c0 < count; c0 += chunk) {
      if (prefetch) {
        const auto [from, to] = ahead.next(in_i, c0, chunk, count);
        for (std::int32_t g = from; g < to; g += 2) __builtin_prefetch(pos + g);
      }
      kept += kernel::close_pairs<isa, Periodic>(in_i + c0, in_j + c0, std::min(chunk, count - c0), near_skin_, pos,
                                                 law.length, near_i + kept, near_j + kept);
    }
    near_count_[b] = kept;
  }
  // The near pairs in chunks, each filtered to its touching pairs, whose forces follow at once: the
  // chunk's grains are still in cache, and its touching pairs (16 kB) in L1 (filtered for the whole
  // block first, they are read back from L2 and the block's positions fetched twice).
  const std::size_t m = near_count_[b];
  constexpr std::size_t chunk = 2048;
  alignas(64) std::int32_t ti[chunk], tj[chunk];
  std::size_t n = 0;
  double max_overlap = 0;
  Ahead ahead{blk.own.lo, blk.ahead};
  for (std::size_t c0 = 0, cn = 0; c0 < m; c0 += cn) {
    cn = std::min(chunk, m - c0);
    if (map.quarter > 0 && near_i[c0 + cn - 1] - near_i[c0] >= map.quarter)
      cn = static_cast<std::size_t>(std::lower_bound(near_i + c0, near_i + c0 + cn, near_i[c0] + map.quarter) -
                                    (near_i + c0));
    if (prefetch) {
      const auto [from, to] = ahead.next(near_i, c0, chunk, m);
      prefetch_lines(pos, mot, slots, oi, mask, from, to);
    }
    reach(blk.split ? static_cast<std::int32_t>(p_.size()) : near_i[std::min(m, c0 + cn + chunk) - 1] + blk.ahead + 1);
    const std::size_t k = kernel::close_pairs<isa, Periodic>(near_i + c0, near_j + c0, cn, 0.0, pos, law.length, ti, tj);
    n += k;
    max_overlap =
        std::max(max_overlap, kernel::pair_forces<isa, Periodic>(law, pos, mot, ti, tj, k, slots, oi, oj, mask));
    if (!blk.split && c0 + cn < m) chunk_done(near_i[c0 + cn] - blk.behind);
  }
  block_contacts_[b] = static_cast<std::int64_t>(n);
  block_overlap_[b] = max_overlap;
}

kernel::PairLaw Engine::pair_law() const {
  kernel::PairLaw law;
  const auto& pair = cfg_.table.pair;
  const PairCoefficients by_kind[3] = {pair[small][small], pair[small][large], pair[large][large]};
  for (int kind = 0; kind < 3; ++kind) {
    law.k[kind] = by_kind[kind].k;
    law.gamma[kind] = by_kind[kind].gamma;
    law.mu[kind] = by_kind[kind].mu;
    law.gamma_t[kind] = by_kind[kind].gamma_t;
  }
  law.length = cfg_.drum_length;
  return law;
}

int Engine::map_slots(const int* owner, int nt, SlotMap* map) {
  const int nb = static_cast<int>(blocks_.size());
  const std::int32_t w = cfg_.ring_slots;
  std::vector<std::int32_t> ring_end(2 * static_cast<std::size_t>(nt), std::numeric_limits<std::int32_t>::min());
  std::vector<int> own_blocks(static_cast<std::size_t>(nt), 0);
  int rings = 0;
  for (int b = 0; b < nb; ++b) {
    const Block& blk = blocks_[b];
    map[b] = {slots_.data(), static_cast<std::ptrdiff_t>(blk.own.offset) - blk.own.lo,
              static_cast<std::ptrdiff_t>(blk.other.offset) - blk.other.lo, -1, 0};
    const int u = owner[b];
    if (u < 0) continue;
    const int k = own_blocks[static_cast<std::size_t>(u)]++;
    // A ring holds the slots of the grains added to and not yet closed: with a chunk's grains
    // spanning at most a quarter of it, its pairs' j at most a quarter past their i and the sweep
    // closing grains at most a quarter behind, those span less than the ring. Grains that another
    // block's sweep waits for would stay in it for the rest of the step: the block's window must meet
    // no window of another thread's block or of the wrapping pairs'. A ring shorter than half the
    // window saves little.
    if (w == 0 || blk.split || blk.behind > 0 || blk.ahead > w / 4 || blk.own.hi - blk.own.lo < 2 * w) continue;
    bool alone = true;
    for (int c = 0; c < nb && alone; ++c)
      if (c != b && (owner[c] != u || blocks_[c].split))
        alone = !blocks_[c].reaches(blk.own.lo, blk.own.hi);
    // The thread's blocks take its two rings in turn; one reuses a ring once the block before it in
    // that ring is closed, which its window ending before this one's begins ensures.
    const std::size_t r = 2 * static_cast<std::size_t>(u) + static_cast<std::size_t>(k % 2);
    if (!alone || ring_end[r] > blk.own.lo) continue;
    ring_end[r] = blk.own.hi;
    map[b] = {rings_.data() + r * (static_cast<std::size_t>(w) + buffer_gap), 0, 0, w - 1, w / 4};
    ++rings;
  }
  return rings;
}

// What the threads of one forces_and_close pass share: the pass's constants, the threads' sums of a
// step, the blocks' stamps and the barrier.
struct Engine::Pass {
  // Each thread's sums of a step, in two sets, a step's and the next's, so that a thread may go on to
  // the next step while another still reads the last one's; a third for displacements measured late.
  struct alignas(64) Tally {
    std::int64_t contacts;
    double max_overlap, max_d2, max_v2;
  };
  // The step of this pass in which a block last ran, for the blocks whose windows reach another
  // thread's grains: that thread closes those grains once it reads the step here.
  struct alignas(64) Stamp {
    std::atomic<std::int64_t> step{-1};
  };
  Close close;
  kernel::PairLaw law;
  std::int64_t n;
  GrainArrays a;
  Walls w;
  double h;
  // Only grains in the end layers at the last build can reach a cap before the next one (a layer is
  // deeper than a large grain's radius and half a skin); in the transverse order, any grain.
  std::int64_t cap_lo, cap_hi;
  int nb;
  std::int64_t pairs;
  bool prefetch_close;
  std::size_t most;
  std::vector<Tally> tallies;
  std::vector<Stamp> stamps;
  SpinBarrier barrier;
};

// One thread's part of a pass: the blocks it owns and the order it runs them in, the grains it
// closes (its range, those it leaves for the end of a step, the slots it zeroes and fetches for
// others), the step's sums, and the run's state, which every thread keeps alike. Each thread runs
// its blocks of the pair list in order, putting the pairs' forces into the block buffers, and closes
// each grain of its range as soon as no block left to run can read it or add to it (Engine's
// forces_and_close says why).
template <bool Periodic>
class Engine::Sweep {
public:
  Sweep(Engine& e, Pass& pass, const Run& run);
  // The steps, until the run ends or the list is due; then the run's state to the engine (one thread).
  void steps();
  void publish(Run& run);

private:
  // Each block's windows' share of grains [lo, hi), as slot ranges.
  struct Part {
    int block;
    std::int64_t lo, hi;
    std::ptrdiff_t offset;  // of grain g's slot: g + offset
    bool fetched;
  };
  void own_blocks();
  void plan_grains();
  // Thread u's grains: from the first grain of its first block to that of the next thread's, so that
  // it closes about the grains its own blocks reach.
  std::int64_t first_grain(int u) const;
  std::int64_t last_grain(int u) const { return u + 1 < nt_ ? first_grain(u + 1) : pass_.n; }
  // Whether block b's windows reach thread u's grains.
  bool reaches_thread(int b, int u) const { return e_.blocks_[b].reaches(first_grain(u), last_grain(u)); }
  // Whether block b's windows reach grains of another thread than its owner.
  bool reaches_out(int b) const;
  // Whether thread u's grains take sums of other threads' blocks.
  bool takes_in(int u) const;
  void parts_of(int b, std::int64_t lo, std::int64_t hi, std::vector<Part>& out) const;
  void find_clears();
  void fetch_ready();
  void close_piece_of(std::int64_t i0, std::int64_t i1);
  template <bool K, bool D, bool C>
  void closing(const PieceGrains& g, std::int64_t i0, std::int64_t lo, std::int64_t hi);
  template <bool K, bool D>
  void by_layers(const PieceGrains& g, std::int64_t i0, std::int64_t i1);
  void close_grains(std::int64_t i0, std::int64_t i1);
  void settle(std::int64_t up);
  void reach(std::int32_t up);
  void chunk_done(std::int32_t up);
  // One step's sweep of the thread's blocks and grains, then its sums at the barrier; false once
  // the pass is done.
  void sweep_blocks();
  bool between_steps(std::int64_t parity);

  Engine& e_;
  Pass& pass_;
  const int t_, nt_;
  // The step's own sums, and its kind; and the run's state, which every thread keeps alike.
  std::int64_t contacts_ = 0;
  double max_overlap_ = 0, max_d2_ = 0, max_v2_ = 0;
  Close now_;
  Run mine_;
  bool refresh_, stale_;
  double near_travel_;
  std::int64_t taken_ = 0;
  // Whether the step's pass measures the grains' displacements from the build's positions: only
  // where the travel bound, grown by a few of the last step's moves, might not keep them within.
  bool measure_ = true;
  // Contiguous blocks per thread: a block goes to the thread whose even share of the list holds its
  // middle pair, so that few blocks (a small drum's, the small block of wrapping pairs among them)
  // still share out evenly (blocks dealt round-robin spend their time in cache-line transfers). -1:
  // an empty list's blocks, which nobody runs.
  int owner_[force_blocks];
  std::int64_t r0_ = 0, r1_ = 0;  // the thread's grains
  // The thread's blocks in the order it runs them: first those that reach another thread's grains,
  // so that the other thread finds them run by the end of its own sweep and closes those grains
  // itself, before the step's one barrier.
  int sequence_[force_blocks];
  bool exported_[force_blocks];
  int own_count_ = 0;
  SlotMap map_[force_blocks];
  int rings_ = 0;
  // Who zeroes a block's slots of another thread's grains once they are added. A thread whose own
  // grains take no other thread's sums (the first of two in the transverse order) ends its sweep
  // early and waits at the barrier for the one that closes the grains where they meet: it zeroes
  // them itself after the barrier, so that that one only reads them. Where every thread takes
  // others' sums (a periodic drum's axial order), each zeroes the slots it adds, as it reads them:
  // no thread waits at the barrier with time to spare there.
  bool owner_clears_[force_blocks];
  // The slots this thread zeroes after the barrier: its blocks' windows beyond its grains, where the
  // blocks' near pairs reach them (no other pair adds to a slot), as runs of grains found again
  // whenever the near list is: zeroing the whole windows brings back from the core that read them
  // several times as many lines.
  std::vector<Part> beyond_, clears_;
  std::vector<unsigned char> reached_;
  // Whether the records of this thread's grains closed at the end of a step are written back
  // (write_back): where the blocks that read them are zeroed by their owner. Where every thread
  // takes others' sums, no block's slots are, and writing back both ends' grains costs more than
  // it saves.
  bool late_clean_ = false;
  // The thread's grains that other threads' blocks add to: their slots in those blocks and their
  // records are fetched for the closing as soon as the block has run (`fetch_ready`), while the
  // thread's own blocks still run. Fetched by the closing itself, those lines crossing between the
  // cores keep it waiting: their latency over the few misses a core keeps in flight.
  std::vector<Part> fetches_;
  std::int64_t seq_ = 0;  // the pass's step, as the stamps count them
  // The sums of a piece of grains at a time, in the thread's scratch, which stays in L1: summed in
  // the force columns, they had cost a trip through the cache hierarchy (or memory) and back per
  // grain and step.
  alignas(64) double scratch_[6][close_piece];
  Rim rim_;
  Piece columns_;
  const kernel::SumColumns sums_{scratch_[0], scratch_[1], scratch_[2], scratch_[3], scratch_[4], scratch_[5]};
  // The sweep: grains [r0, cursor) are closed or left for later (`later`). A block still to run, or
  // another thread's, may read and add to the grains of its windows.
  std::vector<Range> later_;
  std::int64_t cursor_ = 0;
  bool ran_[force_blocks];
  int running_ = -1;
  // Closing in pieces of at least this many grains keeps each piece's fixed cost (a pass over the
  // blocks, three wall variants, the records) small, its data still in the core's cache.
  static constexpr std::int64_t settle_grains = 1024;
  std::int64_t lag_ = settle_grains;  // for a block in a ring, a quarter of it at most
  // The records of other threads' grains that the running block's near pairs reach (its runs of
  // `clears`), fetched a chunk before the one that reads them: written back clean by their thread
  // (write_back), they are copied here while that thread's first block reads them too (fetched
  // while they are still modified there, they would move away from it).
  std::size_t ahead_clear_ = 0;  // the next run of `clears` to fetch
};

template <bool Periodic>
Engine::Sweep<Periodic>::Sweep(Engine& e, Pass& pass, const Run& run)
    : e_(e), pass_(pass), t_(omp_get_thread_num()), nt_(omp_get_num_threads()), now_(pass.close), mine_(run),
      refresh_(e.near_stale_), stale_(e.near_stale_), near_travel_(e.near_travel_) {
  own_blocks();
  plan_grains();
  if (!refresh_) find_clears();
}

template <bool Periodic>
std::int64_t Engine::Sweep<Periodic>::first_grain(int u) const {
  if (u == 0) return 0;
  for (int b = 0; b < pass_.nb; ++b)
    if (owner_[b] >= u && !e_.blocks_[b].split && e_.blocks_[b].own.hi > e_.blocks_[b].own.lo)
      return e_.blocks_[b].own.lo;
  return pass_.n;
}

template <bool Periodic>
bool Engine::Sweep<Periodic>::reaches_out(int b) const {
  for (int u = 0; u < nt_; ++u)
    if (u != owner_[b] && reaches_thread(b, u)) return true;
  return false;
}

template <bool Periodic>
bool Engine::Sweep<Periodic>::takes_in(int u) const {
  for (int b = 0; b < pass_.nb; ++b)
    if (owner_[b] != u && owner_[b] >= 0 && reaches_thread(b, u)) return true;
  return false;
}

template <bool Periodic>
void Engine::Sweep<Periodic>::parts_of(int b, std::int64_t lo, std::int64_t hi, std::vector<Part>& out) const {
  const auto part = [&](const Window& win) {
    const std::int64_t a = std::max<std::int64_t>(win.lo, lo), z = std::min<std::int64_t>(win.hi, hi);
    if (a < z) out.push_back({b, a, z, static_cast<std::ptrdiff_t>(win.offset) - win.lo, false});
  };
  part(e_.blocks_[b].own);
  if (e_.blocks_[b].split) part(e_.blocks_[b].other);
}

// The blocks' owners, the thread's grains and its blocks' order and slot maps.
template <bool Periodic>
void Engine::Sweep<Periodic>::own_blocks() {
  for (int b = 0; b < pass_.nb; ++b) {
    const std::int64_t middle = static_cast<std::int64_t>(e_.blocks_[b].pair_begin + e_.blocks_[b].pair_end) / 2;
    owner_[b] = -1;
    for (int u = 0; u < nt_; ++u)
      if (middle >= pass_.pairs * u / nt_ && middle < pass_.pairs * (u + 1) / nt_) owner_[b] = u;
  }
  r0_ = first_grain(t_);
  r1_ = last_grain(t_);
  for (int pass = 0; pass < 2; ++pass)
    for (int b = 0; b < pass_.nb; ++b) {
      if (owner_[b] != t_) continue;
      exported_[b] = reaches_out(b);
      if (exported_[b] == (pass == 0)) sequence_[own_count_++] = b;
    }
  rings_ = e_.map_slots(owner_, nt_, map_);
}

// Who zeroes which slots, which records are written back, and which are fetched.
template <bool Periodic>
void Engine::Sweep<Periodic>::plan_grains() {
  const int nb = pass_.nb;
  for (int b = 0; b < nb; ++b) owner_clears_[b] = owner_[b] >= 0 && map_[b].quarter == 0 && !takes_in(owner_[b]);
  for (int b = 0; b < nb; ++b)
    if (owner_[b] == t_ && owner_clears_[b]) {
      parts_of(b, 0, r0_, beyond_);
      parts_of(b, r1_, pass_.n, beyond_);
    }
  reached_.assign(beyond_.empty() ? 0 : static_cast<std::size_t>(pass_.n), 0);
  for (int b = 0; b < nb; ++b)
    if (owner_[b] != t_ && owner_clears_[b] && reaches_thread(b, t_)) late_clean_ = true;
  for (int b = 0; b < nb; ++b)
    if (owner_[b] != t_ && owner_[b] >= 0 && map_[b].quarter == 0) parts_of(b, r0_, r1_, fetches_);
}

template <bool Periodic>
void Engine::Sweep<Periodic>::find_clears() {
  clears_.clear();
  for (std::size_t k = 0; k < beyond_.size(); ++k) {
    const int b = beyond_[k].block;
    if (k == 0 || beyond_[k - 1].block != b) {
      const std::size_t first = e_.blocks_[b].pair_begin, last = first + e_.near_count_[b];
      for (std::size_t q = first; q < last; ++q) {
        const std::int32_t i = e_.near_i_[q], j = e_.near_j_[q];
        if (i < r0_ || i >= r1_) reached_[static_cast<std::size_t>(i)] = 1;
        if (j < r0_ || j >= r1_) reached_[static_cast<std::size_t>(j)] = 1;
      }
    }
    const Part& f = beyond_[k];
    for (std::int64_t g = f.lo; g < f.hi; ++g) {
      if (!reached_[static_cast<std::size_t>(g)]) continue;
      reached_[static_cast<std::size_t>(g)] = 0;
      if (!clears_.empty() && clears_.back().block == b && clears_.back().offset == f.offset && clears_.back().hi == g)
        ++clears_.back().hi;
      else
        clears_.push_back({b, g, g + 1, f.offset, false});
    }
  }
}

template <bool Periodic>
void Engine::Sweep<Periodic>::fetch_ready() {
  for (Part& f : fetches_) {
    if (f.fetched || pass_.stamps[f.block].step.load(std::memory_order_acquire) != seq_) continue;
    f.fetched = true;
    for (std::int64_t g = f.lo; g < f.hi; ++g) {
      __builtin_prefetch(e_.slots_.data() + g + f.offset, 1);
      __builtin_prefetch(e_.pos_.data() + g, 1);
      __builtin_prefetch(e_.mot_.data() + g, 1);
    }
  }
}

// Closes grains [i0, i1) of one piece: per grain, gravity, then the blocks in block order, then the
// walls, the same order for any number of threads; then, by the step's kind, nothing more, the
// closing half kick, or that and the next step's opening half kick, drift and records.
template <bool Periodic>
void Engine::Sweep<Periodic>::close_piece_of(std::int64_t i0, std::int64_t i1) {
  const std::int64_t count = i1 - i0, n = pass_.n;
  // The next piece's reference positions, the pass's only stream from memory that the pair
  // loop has not fetched (on drums whose records outgrow the last-level cache).
  if (pass_.prefetch_close && measure_)
    for (std::int64_t g = i1; g < std::min(n, i1 + close_piece); g += 8)
      for (const double* column : {e_.ref_x_.data(), e_.ref_y_.data(), e_.ref_z_.data()}) __builtin_prefetch(column + g);
  kernel::unpack<kernel::native>(e_.pos_.data() + i0, e_.mot_.data() + i0, columns_.columns(), count);
  gravity_sums(columns_.s, pass_.w, sums_, count);
  const auto drain = [&](const Window& win, bool clear) {
    const std::int64_t lo = std::max<std::int64_t>(i0, win.lo), hi = std::min<std::int64_t>(i1, win.hi);
    if (lo >= hi) return;
    const std::ptrdiff_t o = static_cast<std::ptrdiff_t>(win.offset) - win.lo;
    kernel::drain<kernel::native>(sums_.from(lo - i0), e_.slots_.data() + (lo + o), hi - lo, clear);
  };
  // A ring's slots run on to its end and on from its start.
  const auto drain_ring = [&](const SlotMap& m, const Window& win) {
    const std::int64_t lo = std::max<std::int64_t>(i0, win.lo), hi = std::min<std::int64_t>(i1, win.hi);
    for (std::int64_t g = lo; g < hi;) {
      const std::int64_t at = g & m.mask, end = std::min(hi, g + (m.mask + 1 - at));
      kernel::drain<kernel::native>(sums_.from(g - i0), m.slots + at, end - g, true);
      g = end;
    }
  };
  for (int b = 0; b < pass_.nb; ++b) {
    if (map_[b].quarter > 0)
      drain_ring(map_[b], e_.blocks_[b].own);
    else {
      const bool clear = owner_[b] == t_ || !owner_clears_[b];
      drain(e_.blocks_[b].own, clear);
      if (e_.blocks_[b].split) drain(e_.blocks_[b].other, clear);
    }
  }
  // The cylinder's term goes into the sums of the rim's grains first (add_cylinder); then the
  // pass, with the caps' terms in the end layers.
  const auto rim_lo = std::lower_bound(e_.rim_.begin(), e_.rim_.end(), i0);
  const auto rim_hi = std::lower_bound(rim_lo, e_.rim_.end(), i1);
  const WallTally c =
      add_cylinder(columns_, sums_, pass_.w, e_.rim_.data() + (rim_lo - e_.rim_.begin()), rim_hi - rim_lo, i0, rim_);
  contacts_ += c.contacts;
  max_overlap_ = std::max(max_overlap_, c.max_overlap);
  const GrainArrays& a = pass_.a;
  const PieceGrains g{e_.ref_x_.data() + i0, e_.ref_y_.data() + i0, e_.ref_z_.data() + i0,
                      kernel::SumColumns{a.fx, a.fy, a.fz, a.tx, a.ty, a.tz}.from(i0)};
  if (now_ == Close::none) by_layers<false, false>(g, i0, i1);
  if (now_ == Close::kick) {
    by_layers<true, false>(g, i0, i1);
    e_.store_columns(columns_.columns(), i0, count);
  }
  if (now_ == Close::kick_and_drift) {
    by_layers<true, true>(g, i0, i1);
    kernel::pack<kernel::native>(columns_.columns(), e_.pos_.data() + i0, e_.mot_.data() + i0, 0, count);
  }
}

template <bool Periodic>
template <bool K, bool D, bool C>
void Engine::Sweep<Periodic>::closing(const PieceGrains& g, std::int64_t i0, std::int64_t lo, std::int64_t hi) {
  if (lo >= hi) return;
  const double dt = e_.dt();
  const Closed cl = measure_ ? close_range<K, D, C, true>(columns_.columns(), sums_, g, pass_.w, pass_.h, dt, lo - i0, hi - i0)
                             : close_range<K, D, C, false>(columns_.columns(), sums_, g, pass_.w, pass_.h, dt, lo - i0, hi - i0);
  contacts_ += cl.walls.contacts;
  max_overlap_ = std::max(max_overlap_, cl.walls.max_overlap);
  max_d2_ = std::max(max_d2_, cl.travel.max_d2);
  max_v2_ = std::max(max_v2_, cl.travel.max_v2);
}

template <bool Periodic>
template <bool K, bool D>
void Engine::Sweep<Periodic>::by_layers(const PieceGrains& g, std::int64_t i0, std::int64_t i1) {
  closing<K, D, true>(g, i0, i0, std::min(i1, pass_.cap_lo));
  closing<K, D, false>(g, i0, std::max(i0, pass_.cap_lo), std::min(i1, pass_.cap_hi));
  closing<K, D, true>(g, i0, std::max(i0, pass_.cap_hi), i1);
}

// Pieces on a fixed grid, so that the pass's loops run in whole vectors.
template <bool Periodic>
void Engine::Sweep<Periodic>::close_grains(std::int64_t i0, std::int64_t i1) {
  for (std::int64_t lo = i0; lo < i1;) {
    const std::int64_t hi = std::min(i1, (lo / close_piece + 1) * close_piece);
    close_piece_of(lo, hi);
    lo = hi;
  }
}

// The sweep stops at a grain that one of its own blocks still to run reaches, and leaves for the end
// of the step the grains that other threads' blocks reach, and those that its wrapping pairs reach
// in the first layer (so that it goes on past them). The block that runs reads no grain below `up`
// any more.
template <bool Periodic>
void Engine::Sweep<Periodic>::settle(std::int64_t up) {
  up = std::min(up, r1_);
  while (cursor_ < up) {
    std::int64_t covered = cursor_, cut = up;
    bool stop = false;
    const auto test = [&](const Window& win, bool mine) {
      if (win.lo <= cursor_ && cursor_ < win.hi) {
        if (mine)
          stop = true;
        else
          covered = std::max<std::int64_t>(covered, win.hi);
      } else if (win.lo > cursor_)
        cut = std::min<std::int64_t>(cut, win.lo);
    };
    for (int b = 0; b < pass_.nb; ++b) {
      if (owner_[b] == t_ && (ran_[b] || b == running_)) continue;
      test(e_.blocks_[b].own, owner_[b] == t_);
      if (e_.blocks_[b].split) test(e_.blocks_[b].other, false);
    }
    if (stop) return;
    if (covered > cursor_) {
      const std::int64_t end = std::min(up, covered);
      later_.push_back({cursor_, end});
      cursor_ = end;
    } else {
      close_grains(cursor_, cut);
      cursor_ = cut;
    }
  }
}

template <bool Periodic>
void Engine::Sweep<Periodic>::reach(std::int32_t up) {
  for (; ahead_clear_ < clears_.size() && clears_[ahead_clear_].block == running_ && clears_[ahead_clear_].lo < up;
       ++ahead_clear_)
    for (std::int64_t g = clears_[ahead_clear_].lo; g < clears_[ahead_clear_].hi; ++g) {
      __builtin_prefetch(e_.pos_.data() + g);
      __builtin_prefetch(e_.mot_.data() + g);
    }
}

template <bool Periodic>
void Engine::Sweep<Periodic>::chunk_done(std::int32_t up) {
  if (!fetches_.empty()) fetch_ready();
  if (up - cursor_ >= lag_) settle(up);
}

template <bool Periodic>
void Engine::Sweep<Periodic>::sweep_blocks() {
  const int nb = pass_.nb;
  contacts_ = 0;
  max_overlap_ = max_d2_ = max_v2_ = 0;
  later_.clear();
  for (Part& f : fetches_) f.fetched = false;
  cursor_ = r0_;
  std::fill(ran_, ran_ + nb, false);
  for (int k = 0; k < own_count_; ++k) {
    const int b = sequence_[k];
    running_ = b;
    lag_ = map_[b].quarter > 0 ? std::min<std::int64_t>(settle_grains, map_[b].quarter) : settle_grains;
    ahead_clear_ = 0;
    while (ahead_clear_ < clears_.size() && clears_[ahead_clear_].block != b) ++ahead_clear_;
    e_.block_forces<Periodic>(b, map_[b], pass_.law, refresh_, [&](std::int32_t up) { reach(up); },
                              [&](std::int32_t up) { chunk_done(up); });
    if (exported_[b]) pass_.stamps[b].step.store(seq_, std::memory_order_release);
    ran_[b] = true;
    running_ = -1;
    if (!fetches_.empty()) fetch_ready();
    settle(r1_);
  }
  settle(r1_);  // for a thread without blocks
  // The grains left for later, once the other threads' blocks that reach them have run.
  for (const Range& r : later_) {
    for (int b = 0; b < nb; ++b)
      if (owner_[b] != t_ && owner_[b] >= 0 && e_.blocks_[b].reaches(r.lo, r.hi))
        SpinBarrier::spin_until([&] { return pass_.stamps[b].step.load(std::memory_order_acquire) == seq_; });
    if (!fetches_.empty()) fetch_ready();
    close_grains(r.lo, r.hi);
    if (late_clean_) {
      write_back(e_.pos_.data() + r.lo, e_.pos_.data() + r.hi);
      write_back(e_.mot_.data() + r.lo, e_.mot_.data() + r.hi);
    }
  }
  for (int b = 0; b < nb; ++b)
    if (owner_[b] == t_) {
      contacts_ += e_.block_contacts_[b];
      max_overlap_ = std::max(max_overlap_, e_.block_overlap_[b]);
    }
}

// The step's sums from every thread (one barrier), and what advance() does between two steps, alike
// on every thread; false when the pass ends.
template <bool Periodic>
bool Engine::Sweep<Periodic>::between_steps(std::int64_t parity) {
  Pass::Tally* set = pass_.tallies.data() + static_cast<std::size_t>(parity) * pass_.most;
  set[t_] = {contacts_, max_overlap_, max_d2_, max_v2_};
  if (refresh_) find_clears();
  pass_.barrier.wait(nt_);
  for (const Part& c : clears_)
    std::fill(e_.slots_.begin() + (c.lo + c.offset), e_.slots_.begin() + (c.hi + c.offset), kernel::Slot{});
  contacts_ = 0;
  max_overlap_ = max_d2_ = max_v2_ = 0;
  for (int u = 0; u < nt_; ++u) {
    const Pass::Tally& y = set[u];
    contacts_ += y.contacts;
    max_overlap_ = std::max(max_overlap_, y.max_overlap);
    max_d2_ = std::max(max_d2_, y.max_d2);
    max_v2_ = std::max(max_v2_, y.max_v2);
  }
  if (refresh_) {
    stale_ = false;
    near_travel_ = 0;
  }
  if (now_ == Close::kick_and_drift) {
    near_travel_ += e_.step_travel(max_v2_);
    mine_.last_travel = e_.step_travel(max_v2_);
    mine_.travel = e_.travelled(mine_.travel, mine_.last_travel);
    if (!measure_ && !e_.within_build(mine_.travel)) {
      // The step outran the bound's allowance: its displacements are measured in a pass of their own.
      const GrainRange r = thread_grains(pass_.n);
      double d2 = 0;
      for (std::int64_t i = r.first; i < r.second; ++i) {
        const double dx = e_.pos_[i].x - e_.ref_x_[i], dy = e_.pos_[i].y - e_.ref_y_[i], dz = e_.pos_[i].z - e_.ref_z_[i];
        d2 = std::max(d2, dx * dx + dy * dy + dz * dz);
      }
      Pass::Tally* measured = pass_.tallies.data() + 2 * pass_.most;
      measured[t_].max_d2 = d2;
      pass_.barrier.wait(nt_);
      for (int u = 0; u < nt_; ++u) max_d2_ = std::max(max_d2_, measured[u].max_d2);
    }
  }
  if (now_ == Close::none) return false;
  ++mine_.done;
  ++taken_;
  // A NaN (compares false) is kept: it is above any limit.
  if (!std::isnan(mine_.max_overlap) && !(max_overlap_ <= mine_.max_overlap)) mine_.max_overlap = max_overlap_;
  if (now_ == Close::kick) return false;
  // The next step has begun in this pass: it is finished, then the run ends.
  if (!(max_overlap_ <= mine_.overlap_limit)) mine_.steps = mine_.done + 1;
  if (e_.near_due(near_travel_)) stale_ = true;
  if (e_.rebuild_due(max_d2_)) return false;
  refresh_ = stale_;
  return true;
}

// The steps, each closed as the last of the run (kick) or followed by the next one's opening (kick
// and drift), until the run ends or the list is due: one region for them all and one barrier a
// step, where a region a step had cost libgomp's futex calls to start and end it.
template <bool Periodic>
void Engine::Sweep<Periodic>::steps() {
  for (std::int64_t parity = 0;; ++seq_, parity ^= 1) {
    if (pass_.close != Close::none) now_ = mine_.done + 1 >= mine_.steps ? Close::kick : Close::kick_and_drift;
    measure_ = !e_.within_build(mine_.travel + e_.cfg_.measure_ahead * mine_.last_travel);
    sweep_blocks();
    if (!between_steps(parity)) break;
  }
}

template <bool Periodic>
void Engine::Sweep<Periodic>::publish(Run& run) {
  e_.ring_blocks_ = rings_;
  mine_.max_d2 = max_d2_;
  run = mine_;
  e_.stats_ = {contacts_, max_overlap_};
  e_.near_stale_ = stale_;
  e_.near_travel_ = near_travel_;
  e_.step_ += taken_;
}

void Engine::forces_and_close(Close close, Run& run) {
  if (cfg_.periodic)
    forces_and_close<true>(close, run);
  else
    forces_and_close<false>(close, run);
}

template <bool Periodic>
void Engine::forces_and_close(Close close, Run& run) {
  const std::int64_t n = static_cast<std::int64_t>(p_.size());
  const int nb = static_cast<int>(blocks_.size());
  const std::size_t most = static_cast<std::size_t>(std::max(threads(), 1));
  const std::size_t ring_size = 2 * most * (static_cast<std::size_t>(cfg_.ring_slots) + buffer_gap);
  if (rings_.size() < ring_size) rings_.assign(ring_size, kernel::Slot{});
  std::int64_t cap_lo = 0, cap_hi = n;
  if (!cfg_.periodic) {
    cap_lo = transverse_ ? n : layer_first(1);
    cap_hi = transverse_ ? n : layer_first(layer_.count - 1);
  }
  Pass pass{close,
            pair_law(),
            n,
            arrays_of(p_),
            walls_of(cfg_, omega_),
            0.5 * dt(),
            cap_lo,
            cap_hi,
            nb,
            static_cast<std::int64_t>(pair_i_.size()),
            p_.size() >= prefetch_grains,
            most,
            std::vector<Pass::Tally>(3 * most),
            std::vector<Pass::Stamp>(static_cast<std::size_t>(nb)),
            {}};
#pragma omp parallel if (parallel())
  {
    Sweep<Periodic> sweep(*this, pass, run);
    sweep.steps();
#pragma omp master
    sweep.publish(run);
  }
}

void Engine::pack_range(std::int64_t i0, std::int64_t i1) {
  for (std::int64_t i = i0; i < i1; ++i) species_value_[i] = p_.species[i] == large ? 1.0 : 0.0;
  const kernel::GrainColumns c{p_.x.data(),  p_.y.data(),  p_.z.data(),  p_.radius.data(), p_.vx.data(),
                               p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(),     p_.wz.data(),
                               species_value_.data()};
  kernel::pack<kernel::native>(c, pos_.data(), mot_.data(), i0, i1);
}

void Engine::store_columns(const kernel::GrainColumns& c, std::int64_t i0, std::int64_t count) {
  const std::pair<const double*, std::vector<double>*> fields[] = {
      {c.x, &p_.x}, {c.y, &p_.y}, {c.z, &p_.z}, {c.vx, &p_.vx}, {c.vy, &p_.vy},
      {c.vz, &p_.vz}, {c.wx, &p_.wx}, {c.wy, &p_.wy}, {c.wz, &p_.wz}};
  for (const auto& [from, to] : fields) std::copy_n(from, count, to->data() + i0);
}

void Engine::pack_all(const Team& team) {
  if (team.lead()) {
    pos_.resize(p_.size());
    mot_.resize(p_.size());
    species_value_.resize(p_.size());
  }
  team.sync();
  const GrainRange r = thread_grains(static_cast<std::int64_t>(p_.size()));
  pack_range(r.first, r.second);
}

void Engine::set_reference(const Team& team, const double* px, const double* py, const double* pz) {
  if (team.lead())
    for (auto* v : {&ref_x_, &ref_y_, &ref_z_}) v->resize(p_.size());
  team.sync();
  const GrainRange r = thread_grains(static_cast<std::int64_t>(p_.size()));
  std::copy(px + r.first, px + r.second, ref_x_.data() + r.first);
  std::copy(py + r.first, py + r.second, ref_y_.data() + r.first);
  std::copy(pz + r.first, pz + r.second, ref_z_.data() + r.first);
}

void Engine::kick_and_drift(Run& run) {
  const std::int64_t n = static_cast<std::int64_t>(p_.size());
  const GrainArrays a = arrays_of(p_);
  double max_d2 = 0, max_v2 = 0;
#pragma omp parallel reduction(max : max_d2, max_v2) if (parallel())
  {
    const GrainRange r = thread_grains(n);
    const Travel tr = kick_drift_range(a, p_.x.data(), p_.y.data(), p_.z.data(), ref_x_.data(), ref_y_.data(),
                                       ref_z_.data(), 0.5 * dt(), dt(), r.first, r.second);
    pack_range(r.first, r.second);
    max_d2 = tr.max_d2;
    max_v2 = tr.max_v2;
  }
  near_travel_ += step_travel(max_v2);
  run.max_d2 = max_d2;
  run.travel = travelled(std::sqrt(max_d2), 0.0);
  run.last_travel = step_travel(max_v2);
}

bool Engine::list_due(double max_d2) {
  if (near_due(near_travel_)) near_stale_ = true;
  return force_rebuild_ || rebuild_due(max_d2);
}

bool Engine::rebuild_due(double max_d2) const {
  // A pair can close by the sum of both grains' displacements: rebuild at half the skin.
  const double half_skin = 0.5 * cfg_.skin;
  return max_d2 > half_skin * half_skin;
}

void Engine::compute_forces() {
  // A rebuild packs the records itself; otherwise the grains may have been changed from outside.
  if (force_rebuild_)
    rebuild();
  else
    in_team([&](const Team& team) { pack_all(team); });
  Run run;
  forces_and_close(Close::none, run);
}

Engine::Advanced Engine::advance(std::int64_t steps, double max_overlap) {
  Advanced out;
  if (steps <= 0) return out;
  if (ref_x_.size() != p_.size()) rebuild();
  Run run;
  run.steps = steps;
  run.overlap_limit = max_overlap;
  kick_and_drift(run);
  while (run.done < run.steps) {
    if (list_due(run.max_d2)) {
      rebuild_from_records();
      run.travel = 0;  // the build's positions are the grains'
    }
    forces_and_close(Close::kick_and_drift, run);
  }
  out.steps = run.done;
  out.max_overlap = run.max_overlap;
  return out;
}

Energy Engine::energy() const {
  Energy e;
  const std::size_t n = p_.size();
  const Vec3 g = cfg_.gravity;
  for (std::size_t i = 0; i < n; ++i) {
    const double m = 1.0 / p_.inv_mass[i], inertia = 1.0 / p_.inv_inertia[i];
    e.translational += 0.5 * m * (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]);
    e.rotational += 0.5 * inertia * (p_.wx[i] * p_.wx[i] + p_.wy[i] * p_.wy[i] + p_.wz[i] * p_.wz[i]);
    e.potential -= m * (g.x * p_.x[i] + g.y * p_.y[i] + g.z * p_.z[i]);
    const double r = p_.radius[i];
    const unsigned char s = p_.species[i];
    const double rho = std::sqrt(p_.x[i] * p_.x[i] + p_.y[i] * p_.y[i]);
    const double dcyl = rho + r - cfg_.drum_radius;
    if (dcyl > 0) e.elastic += 0.5 * cfg_.table.cylinder[s].k * dcyl * dcyl;
    if (!cfg_.periodic) {
      const double dlo = r - p_.z[i], dhi = p_.z[i] + r - cfg_.drum_length;
      if (dlo > 0) e.elastic += 0.5 * cfg_.table.cap[s].k * dlo * dlo;
      if (dhi > 0) e.elastic += 0.5 * cfg_.table.cap[s].k * dhi * dhi;
    }
  }
  const double l = cfg_.drum_length;
  for (std::size_t k = 0; k < pair_i_.size(); ++k) {
    const int i = pair_i_[k], j = pair_j_[k];
    double dx = p_.x[j] - p_.x[i], dy = p_.y[j] - p_.y[i], dz = p_.z[j] - p_.z[i];
    if (cfg_.periodic) dz = kernel::axial_image(dz, l);
    const double delta = p_.radius[i] + p_.radius[j] - std::sqrt(dx * dx + dy * dy + dz * dz);
    if (delta > 0) e.elastic += 0.5 * cfg_.table.pair[p_.species[i]][p_.species[j]].k * delta * delta;
  }
  return e;
}

}  // namespace drumseg::dem

namespace drumseg::dem {

std::string Engine::describe_worst_contact() const {
  const Particles& p = p_;
  const double l = cfg_.drum_length;
  double worst = 0;
  std::string what = "no contact";
  const auto grain = [&](std::size_t i) {
    std::ostringstream os;
    os << "grain " << p.id[i] << " (" << (p.species[i] == small ? "S" : "L") << ", at x " << p.x[i] << " y " << p.y[i]
       << " z " << p.z[i] << ", speed "
       << std::sqrt(p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]) << " m/s)";
    return os.str();
  };
  for (std::size_t k = 0; k < pair_i_.size(); ++k) {
    const int i = pair_i_[k], j = pair_j_[k];
    double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], dz = p.z[j] - p.z[i];
    if (cfg_.periodic) dz = kernel::axial_image(dz, l);
    const double ov = (p.radius[i] + p.radius[j] - std::sqrt(dx * dx + dy * dy + dz * dz)) /
                      std::min(p.radius[i], p.radius[j]);
    if (ov > worst) {
      worst = ov;
      what = grain(i) + " and " + grain(j);
    }
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i];
    const double walls[3] = {std::hypot(p.x[i], p.y[i]) + r - cfg_.drum_radius,
                             cfg_.periodic ? 0.0 : r - p.z[i], cfg_.periodic ? 0.0 : p.z[i] + r - l};
    const char* names[3] = {"the cylinder", "the cap at z = 0", "the cap at z = l"};
    for (int w = 0; w < 3; ++w)
      if (walls[w] / r > worst) {
        worst = walls[w] / r;
        what = grain(i) + " and " + names[w];
      }
  }
  std::ostringstream os;
  os << "overlap " << worst << " of a radius between " << what;
  return os.str();
}

}  // namespace drumseg::dem
