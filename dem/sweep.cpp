// The thread schedule of a step: the per-grain pass (gravity, the block buffers, the walls, the
// Verlet kicks and drift, on a piece of grains in L1), one block of the pair list (block_forces), and
// the threads' sweep of the steps between two rebuilds (CpuBackend::Pass, CpuBackend::Sweep,
// forces_and_close), with the opening kick and drift of a run of steps (kick_and_drift).
#include "dem/engine_parts.hpp"

#include "dem/integrator.hpp"
#include "dem/walls.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace drumseg::dem {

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
struct Walls : DrumWalls {
  // A grain's weight, from 1 / (1 / m), the grains' inverse masses, as the force sums always had it.
  Vec3 weight[species_count];
  // A grain's inverse mass and inertia, the values of Particles (CpuBackend::add): told by its species
  // in the steps, they are not a stream from memory (2e5 grains: 16 bytes a grain and step).
  double inv_mass[species_count], inv_inertia[species_count];
};

Walls walls_of(const EngineConfig& cfg, double omega) {
  const auto weight = [&](Species s) {
    const double m = 1.0 / (1.0 / cfg.species.mass[s]);
    return Vec3{m * cfg.gravity.x, m * cfg.gravity.y, m * cfg.gravity.z};
  };
  return {drum_walls(cfg.table, cfg.drum_radius, cfg.drum_length, cfg.periodic, cfg.caps_rotate, omega),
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

// A piece's grains at the rim (CpuBackend::plan_rim), gathered: positions, radii and motions in, the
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
void CpuBackend::block_forces(int b, const SlotMap& map, const kernel::PairLaw& law, const SpringStep* spring,
                          bool refresh_near, Reach&& reach, ChunkDone&& chunk_done) {
  constexpr kernel::Isa isa = kernel::native;
  const kernel::Position* pos = pos_.data();
  const kernel::Motion* mot = mot_.data();
  const Block& blk = plan_.blocks()[b];
  // The near pairs of the block's list, when they are due; then the touching pairs of those. Both
  // keep list order, so the touching pairs do not depend on when the near list was refreshed.
  std::int32_t* near_i = pairs_.near_i() + blk.pair_begin;
  std::int32_t* near_j = pairs_.near_j() + blk.pair_begin;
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
    const std::int32_t* in_i = pairs_.i().data() + blk.pair_begin;
    const std::int32_t* in_j = pairs_.j().data() + blk.pair_begin;
    const std::size_t count = blk.pair_end - blk.pair_begin;
    constexpr std::size_t chunk = 1024;
    Ahead ahead{blk.own.lo, blk.ahead};
    std::size_t kept = 0;
    for (std::size_t c0 = 0; c0 < count; c0 += chunk) {
      if (prefetch) {
        const auto [from, to] = ahead.next(in_i, c0, chunk, count);
        for (std::int32_t g = from; g < to; g += 2) __builtin_prefetch(pos + g);
      }
      kept += kernel::close_pairs<isa, Periodic>(in_i + c0, in_j + c0, std::min(chunk, count - c0), pairs_.near_skin(), pos,
                                                 law.length, near_i + kept, near_j + kept);
    }
    pairs_.near_count(b) = kept;
  }
  // The near pairs in chunks, each filtered to its touching pairs, whose forces follow at once: the
  // chunk's grains are still in cache, and its touching pairs (16 kB) in L1 (filtered for the whole
  // block first, they are read back from L2 and the block's positions fetched twice).
  const std::size_t m = pairs_.near_count(b);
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
    max_overlap = std::max(max_overlap, spring ? kernel::pair_forces_spring<Periodic>(law, *spring, pos, mot, ti, tj, k,
                                                                                      slots, oi, oj, mask)
                                               : kernel::pair_forces<isa, Periodic>(law, pos, mot, ti, tj, k, slots, oi,
                                                                                    oj, mask));
    if (!blk.split && c0 + cn < m) chunk_done(near_i[c0 + cn] - blk.behind);
  }
  block_contacts_[b] = static_cast<std::int64_t>(n);
  block_overlap_[b] = max_overlap;
}

kernel::PairLaw CpuBackend::pair_law() const {
  kernel::PairLaw law;
  const auto& pair = cfg_.table.pair;
  const PairCoefficients by_kind[3] = {pair[small][small], pair[small][large], pair[large][large]};
  for (int kind = 0; kind < 3; ++kind) {
    law.k[kind] = by_kind[kind].k;
    law.gamma[kind] = by_kind[kind].gamma;
    law.mu[kind] = by_kind[kind].mu;
    law.gamma_t[kind] = by_kind[kind].gamma_t;
    law.k_t[kind] = by_kind[kind].k_t;
  }
  law.length = cfg_.drum_length;
  return law;
}
// What the threads of one forces_and_close pass share: the pass's constants, the threads' sums of a
// step, the blocks' stamps and the barrier.
struct CpuBackend::Pass {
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
// each grain of its range as soon as no block left to run can read it or add to it (CpuBackend's
// forces_and_close says why).
template <bool Periodic>
class CpuBackend::Sweep {
public:
  Sweep(CpuBackend& e, Pass& pass, const Run& run);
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
  bool reaches_thread(int b, int u) const { return e_.plan_.blocks()[b].reaches(first_grain(u), last_grain(u)); }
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
  // The spring law's state for this step's evaluation (nullptr under the other laws): a step's
  // (its stamp the step it closes) or, in a pass of forces alone, the current state's.
  const SpringStep* spring_step();
  WallTally spring_walls(std::int64_t i0, std::int64_t count);

  CpuBackend& e_;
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
  SpringStep spring_{};
};

template <bool Periodic>
CpuBackend::Sweep<Periodic>::Sweep(CpuBackend& e, Pass& pass, const Run& run)
    : e_(e), pass_(pass), t_(omp_get_thread_num()), nt_(omp_get_num_threads()), now_(pass.close), mine_(run),
      refresh_(e.pairs_.near_stale()), stale_(e.pairs_.near_stale()), near_travel_(e.pairs_.near_travel()) {
  own_blocks();
  plan_grains();
  if (!refresh_) find_clears();
}

template <bool Periodic>
std::int64_t CpuBackend::Sweep<Periodic>::first_grain(int u) const {
  if (u == 0) return 0;
  for (int b = 0; b < pass_.nb; ++b)
    if (owner_[b] >= u && !e_.plan_.blocks()[b].split && e_.plan_.blocks()[b].own.hi > e_.plan_.blocks()[b].own.lo)
      return e_.plan_.blocks()[b].own.lo;
  return pass_.n;
}

template <bool Periodic>
bool CpuBackend::Sweep<Periodic>::reaches_out(int b) const {
  for (int u = 0; u < nt_; ++u)
    if (u != owner_[b] && reaches_thread(b, u)) return true;
  return false;
}

template <bool Periodic>
bool CpuBackend::Sweep<Periodic>::takes_in(int u) const {
  for (int b = 0; b < pass_.nb; ++b)
    if (owner_[b] != u && owner_[b] >= 0 && reaches_thread(b, u)) return true;
  return false;
}

template <bool Periodic>
void CpuBackend::Sweep<Periodic>::parts_of(int b, std::int64_t lo, std::int64_t hi, std::vector<Part>& out) const {
  const auto part = [&](const Window& win) {
    const std::int64_t a = std::max<std::int64_t>(win.lo, lo), z = std::min<std::int64_t>(win.hi, hi);
    if (a < z) out.push_back({b, a, z, static_cast<std::ptrdiff_t>(win.offset) - win.lo, false});
  };
  part(e_.plan_.blocks()[b].own);
  if (e_.plan_.blocks()[b].split) part(e_.plan_.blocks()[b].other);
}

// The blocks' owners, the thread's grains and its blocks' order and slot maps.
template <bool Periodic>
void CpuBackend::Sweep<Periodic>::own_blocks() {
  for (int b = 0; b < pass_.nb; ++b) {
    const std::int64_t middle = static_cast<std::int64_t>(e_.plan_.blocks()[b].pair_begin + e_.plan_.blocks()[b].pair_end) / 2;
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
  rings_ = e_.plan_.map_slots(owner_, nt_, map_);
}

// Who zeroes which slots, which records are written back, and which are fetched.
template <bool Periodic>
void CpuBackend::Sweep<Periodic>::plan_grains() {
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
void CpuBackend::Sweep<Periodic>::find_clears() {
  clears_.clear();
  for (std::size_t k = 0; k < beyond_.size(); ++k) {
    const int b = beyond_[k].block;
    if (k == 0 || beyond_[k - 1].block != b) {
      const std::size_t first = e_.plan_.blocks()[b].pair_begin, last = first + e_.pairs_.near_count(b);
      for (std::size_t q = first; q < last; ++q) {
        const std::int32_t i = e_.pairs_.near_i()[q], j = e_.pairs_.near_j()[q];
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
void CpuBackend::Sweep<Periodic>::fetch_ready() {
  for (Part& f : fetches_) {
    if (f.fetched || pass_.stamps[f.block].step.load(std::memory_order_acquire) != seq_) continue;
    f.fetched = true;
    for (std::int64_t g = f.lo; g < f.hi; ++g) {
      __builtin_prefetch(e_.plan_.slots().data() + g + f.offset, 1);
      __builtin_prefetch(e_.pos_.data() + g, 1);
      __builtin_prefetch(e_.mot_.data() + g, 1);
    }
  }
}

// Closes grains [i0, i1) of one piece: per grain, gravity, then the blocks in block order, then the
// walls, the same order for any number of threads; then, by the step's kind, nothing more, the
// closing half kick, or that and the next step's opening half kick, drift and records.
template <bool Periodic>
void CpuBackend::Sweep<Periodic>::close_piece_of(std::int64_t i0, std::int64_t i1) {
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
    kernel::drain<kernel::native>(sums_.from(lo - i0), e_.plan_.slots().data() + (lo + o), hi - lo, clear);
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
      drain_ring(map_[b], e_.plan_.blocks()[b].own);
    else {
      const bool clear = owner_[b] == t_ || !owner_clears_[b];
      drain(e_.plan_.blocks()[b].own, clear);
      if (e_.plan_.blocks()[b].split) drain(e_.plan_.blocks()[b].other, clear);
    }
  }
  // The cylinder's term goes into the sums of the rim's grains first (add_cylinder); then the
  // pass, with the caps' terms in the end layers.
  const auto rim_lo = std::lower_bound(e_.plan_.rim().begin(), e_.plan_.rim().end(), i0);
  const auto rim_hi = std::lower_bound(rim_lo, e_.plan_.rim().end(), i1);
  const WallTally c =
      spring_step() ? spring_walls(i0, count)
                    : add_cylinder(columns_, sums_, pass_.w, e_.plan_.rim().data() + (rim_lo - e_.plan_.rim().begin()),
                                   rim_hi - rim_lo, i0, rim_);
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
void CpuBackend::Sweep<Periodic>::closing(const PieceGrains& g, std::int64_t i0, std::int64_t lo, std::int64_t hi) {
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
void CpuBackend::Sweep<Periodic>::by_layers(const PieceGrains& g, std::int64_t i0, std::int64_t i1) {
  // The spring law's walls, caps included, are in the sums already (spring_walls).
  if (spring_step()) {
    closing<K, D, false>(g, i0, i0, i1);
    return;
  }
  closing<K, D, true>(g, i0, i0, std::min(i1, pass_.cap_lo));
  closing<K, D, false>(g, i0, std::max(i0, pass_.cap_lo), std::min(i1, pass_.cap_hi));
  closing<K, D, true>(g, i0, std::max(i0, pass_.cap_hi), i1);
}

// Pieces on a fixed grid, so that the pass's loops run in whole vectors.
template <bool Periodic>
void CpuBackend::Sweep<Periodic>::close_grains(std::int64_t i0, std::int64_t i1) {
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
void CpuBackend::Sweep<Periodic>::settle(std::int64_t up) {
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
      test(e_.plan_.blocks()[b].own, owner_[b] == t_);
      if (e_.plan_.blocks()[b].split) test(e_.plan_.blocks()[b].other, false);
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
void CpuBackend::Sweep<Periodic>::reach(std::int32_t up) {
  for (; ahead_clear_ < clears_.size() && clears_[ahead_clear_].block == running_ && clears_[ahead_clear_].lo < up;
       ++ahead_clear_)
    for (std::int64_t g = clears_[ahead_clear_].lo; g < clears_[ahead_clear_].hi; ++g) {
      __builtin_prefetch(e_.pos_.data() + g);
      __builtin_prefetch(e_.mot_.data() + g);
    }
}

template <bool Periodic>
void CpuBackend::Sweep<Periodic>::chunk_done(std::int32_t up) {
  if (!fetches_.empty()) fetch_ready();
  if (up - cursor_ >= lag_) settle(up);
}

template <bool Periodic>
void CpuBackend::Sweep<Periodic>::sweep_blocks() {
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
    e_.block_forces<Periodic>(b, map_[b], pass_.law, spring_step(), refresh_, [&](std::int32_t up) { reach(up); },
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
      if (owner_[b] != t_ && owner_[b] >= 0 && e_.plan_.blocks()[b].reaches(r.lo, r.hi))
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

template <bool Periodic>
const SpringStep* CpuBackend::Sweep<Periodic>::spring_step() {
  if (!e_.cfg_.table.spring) return nullptr;
  const bool commit = now_ != Close::none;
  spring_ = {&e_.history_, e_.p_.id.data(), e_.step_ + taken_ + (commit ? 1 : 0), commit ? e_.dt() : 0.0, commit};
  return &spring_;
}

// The spring law's walls for grains [i0, i0 + count) of the piece: the cylinder's and the caps' forces
// with each grain's springs against them (ContactHistory::WallSprings), added into the sums.
template <bool Periodic>
WallTally CpuBackend::Sweep<Periodic>::spring_walls(std::int64_t i0, std::int64_t count) {
  const SpringStep& st = *spring_step();
  const Walls& w = pass_.w;
  const Piece& c = columns_;
  WallTally t;
  for (std::int64_t k = 0; k < count; ++k) {
    ContactHistory::WallSprings& held = st.history->walls(static_cast<std::size_t>(i0 + k));
    const bool large = c.s[k] > 0;
    const double r = c.r[k];
    const auto add = [&](const WallContact& at, const PairCoefficients& coefficients, Spring& xi) {
      Spring s = xi;
      const WallForce f = spring_wall_force(coefficients, at, r, c.vx[k], c.vy[k], c.vz[k], c.wx[k], c.wy[k], c.wz[k],
                                            st.dt, s);
      if (st.commit) xi = s;
      sums_.fx[k] += f.fx;
      sums_.fy[k] += f.fy;
      sums_.fz[k] += f.fz;
      sums_.tx[k] += f.tx;
      sums_.ty[k] += f.ty;
      sums_.tz[k] += f.tz;
      t.contacts += at.delta > 0;
      t.max_overlap = std::max(t.max_overlap, at.delta / r);
    };
    add(w.cylinder.contact(c.x[k], c.y[k], c.z[k], r), w.cylinder.coefficients(large), held.cylinder);
    add(w.low.contact(c.x[k], c.y[k], c.z[k], r), w.low.coefficients(large), held.low);
    add(w.high.contact(c.x[k], c.y[k], c.z[k], r), w.high.coefficients(large), held.high);
  }
  return t;
}

// The step's sums from every thread (one barrier), and what advance() does between two steps, alike
// on every thread; false when the pass ends.
template <bool Periodic>
bool CpuBackend::Sweep<Periodic>::between_steps(std::int64_t parity) {
  Pass::Tally* set = pass_.tallies.data() + static_cast<std::size_t>(parity) * pass_.most;
  set[t_] = {contacts_, max_overlap_, max_d2_, max_v2_};
  if (refresh_) find_clears();
  pass_.barrier.wait(nt_);
  for (const Part& c : clears_)
    std::fill(e_.plan_.slots().begin() + (c.lo + c.offset), e_.plan_.slots().begin() + (c.hi + c.offset), kernel::Slot{});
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
  if (e_.pairs_.near_due(near_travel_)) stale_ = true;
  if (e_.rebuild_due(max_d2_)) return false;
  refresh_ = stale_;
  return true;
}

// The steps, each closed as the last of the run (kick) or followed by the next one's opening (kick
// and drift), until the run ends or the list is due: one region for them all and one barrier a
// step, where a region a step had cost libgomp's futex calls to start and end it.
template <bool Periodic>
void CpuBackend::Sweep<Periodic>::steps() {
  for (std::int64_t parity = 0;; ++seq_, parity ^= 1) {
    if (pass_.close != Close::none) now_ = mine_.done + 1 >= mine_.steps ? Close::kick : Close::kick_and_drift;
    measure_ = !e_.within_build(mine_.travel + e_.cfg_.measure_ahead * mine_.last_travel);
    sweep_blocks();
    if (!between_steps(parity)) break;
  }
}

template <bool Periodic>
void CpuBackend::Sweep<Periodic>::publish(Run& run) {
  e_.ring_blocks_ = rings_;
  mine_.max_d2 = max_d2_;
  run = mine_;
  e_.stats_ = {contacts_, max_overlap_};
  e_.pairs_.set_near(stale_, near_travel_);
  e_.step_ += taken_;
}

void CpuBackend::forces_and_close(Close close, Run& run) {
  if (cfg_.periodic)
    forces_and_close<true>(close, run);
  else
    forces_and_close<false>(close, run);
}

template <bool Periodic>
void CpuBackend::forces_and_close(Close close, Run& run) {
  const std::int64_t n = static_cast<std::int64_t>(p_.size());
  const int nb = static_cast<int>(plan_.blocks().size());
  const std::size_t most = static_cast<std::size_t>(std::max(threads(), 1));
  plan_.size_rings(most);
  std::int64_t cap_lo = 0, cap_hi = n;
  if (!cfg_.periodic) {
    cap_lo = grid_.transverse() ? n : grid_.layer_first(1);
    cap_hi = grid_.transverse() ? n : grid_.layer_first(grid_.layers().count - 1);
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
            static_cast<std::int64_t>(pairs_.size()),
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
  if (cfg_.table.spring && history_.overflowed())
    throw std::runtime_error("contact history: a grain touches more than " + std::to_string(ContactHistory::capacity) +
                             " grains of greater id at once (dem/contact_history.hpp's capacity)");
}

void CpuBackend::kick_and_drift(Run& run) {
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
  pairs_.add_near_travel(step_travel(max_v2));
  run.max_d2 = max_d2;
  run.travel = travelled(std::sqrt(max_d2), 0.0);
  run.last_travel = step_travel(max_v2);
}
}  // namespace drumseg::dem
