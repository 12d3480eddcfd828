// The slab backend (dem/slab_backend.hpp): the slabs, their exchanges over MPI, the forces in the
// CPU backend's order.
#include "dem/slab_backend.hpp"

#include "dem/engine_parts.hpp"
#include "dem/ranks.hpp"
#include "dem/walls.hpp"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <string>

namespace drumseg::dem {

namespace {

// Message tags, one per exchange, so that two ranks that are each other's up and down (two ranks
// around a periodic axis) never take one message for another.
enum Tag : int { ghosts_tag = 1, motions_tag, partials_tag, counts_tag };

int peer(int r) { return r < 0 ? MPI_PROC_NULL : r; }

// Below this many pairs in a rank's list (at 2-5 pairs a grain, about CpuBackend's threshold of
// 1,024 grains) a parallel region for their forces is taken to cost more than it saves; not measured.
constexpr std::size_t parallel_pairs = 2048;

// `out` sent to `dest` while as many items as `src` sends arrive (none from no rank).
template <class T>
std::vector<T> exchange(const std::vector<T>& out, int dest, int src, int tag) {
  unsigned long long n_out = out.size(), n_in = 0;
  MPI_Sendrecv(&n_out, 1, MPI_UNSIGNED_LONG_LONG, peer(dest), counts_tag, &n_in, 1, MPI_UNSIGNED_LONG_LONG, peer(src),
               counts_tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  std::vector<T> in(n_in);
  MPI_Sendrecv(out.data(), static_cast<int>(n_out * sizeof(T)), MPI_BYTE, peer(dest), tag, in.data(),
               static_cast<int>(n_in * sizeof(T)), MPI_BYTE, peer(src), tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return in;
}

// `out` sent to `dest` while at most `most` items arrive from `src` (none from no rank).
template <class T>
std::vector<T> exchange_at_most(const std::vector<T>& out, int dest, int src, int tag, std::size_t most) {
  std::vector<T> in(most);
  MPI_Status status;
  MPI_Sendrecv(out.data(), static_cast<int>(out.size() * sizeof(T)), MPI_BYTE, peer(dest), tag, in.data(),
               static_cast<int>(most * sizeof(T)), MPI_BYTE, peer(src), tag, MPI_COMM_WORLD, &status);
  int bytes = 0;
  MPI_Get_count(&status, MPI_BYTE, &bytes);
  in.resize(src < 0 ? 0 : static_cast<std::size_t>(bytes) / sizeof(T));
  return in;
}

// A ghost's position and motion, exchanged at every step.
struct Moving {
  double x, y, z, vx, vy, vz, wx, wy, wz;
};

}  // namespace

void SlabBackend::Local::resize(std::size_t n) {
  p.resize(n);
  for (auto* v : {&rx, &ry, &rz}) v->resize(n);
}

SlabBackend::Grain SlabBackend::record(const Particles& p, const std::vector<double>& rx, const std::vector<double>& ry,
                                       const std::vector<double>& rz, std::size_t i) {
  return {p.x[i],  p.y[i],  p.z[i],  p.vx[i],     p.vy[i],       p.vz[i],          p.wx[i], p.wy[i],
          p.wz[i], p.fx[i], p.fy[i], p.fz[i],     p.tx[i],       p.ty[i],          p.tz[i], p.radius[i],
          p.inv_mass[i], p.inv_inertia[i], rx[i], ry[i], rz[i], p.id[i], p.label[i], p.species[i]};
}

void SlabBackend::Local::set(std::size_t i, const Grain& g) {
  p.x[i] = g.x; p.y[i] = g.y; p.z[i] = g.z; p.vx[i] = g.vx; p.vy[i] = g.vy; p.vz[i] = g.vz;
  p.wx[i] = g.wx; p.wy[i] = g.wy; p.wz[i] = g.wz; p.fx[i] = g.fx; p.fy[i] = g.fy; p.fz[i] = g.fz;
  p.tx[i] = g.tx; p.ty[i] = g.ty; p.tz[i] = g.tz; p.radius[i] = g.radius; p.inv_mass[i] = g.inv_mass;
  p.inv_inertia[i] = g.inv_inertia; rx[i] = g.rx; ry[i] = g.ry; rz[i] = g.rz;
  p.id[i] = g.id; p.label[i] = g.label; p.species[i] = g.species;
}

SlabBackend::SlabBackend(EngineConfig config) : global_(config), grid_(config), list_(config) {
  global_.single_threaded();
  const int n = ranks::size();
  const std::string on = std::to_string(n) + (n == 1 ? " rank" : " ranks");
  if (config.table.spring)
    throw std::invalid_argument("contact.tangential: \"spring\" on " + on +
                                ": the slab backend does not carry contact history across slabs yet; run it on one rank");
  if (grid_.transverse())
    throw std::invalid_argument("drum.length: " + on +
                                ": the slab backend cuts the drum along its axis, and a drum shorter than its diameter "
                                "(periodic) or half of it (caps) is sorted across it; run it on one rank");
  slabs_ = cut_slabs(grid_.layers().count, n, config.periodic);
  rank_ = ranks::rank();
  up_ = slabs_.up(rank_);
  down_ = slabs_.down(rank_);
  block_count_ = block_count_for(grid_.layers().count, grid_.layers().wrap);
}

void SlabBackend::scatter() {
  const CellGrid& g = global_.grid();
  // The grains of layers [from, to) of the whole drum.
  const auto grains = [&](int from, int to) {
    std::vector<Grain> out;
    for (std::int32_t i = g.layer_first(from); i < g.layer_first(to); ++i)
      out.push_back(record(global_.particles(), global_.reference_x(), global_.reference_y(), global_.reference_z(),
                           static_cast<std::size_t>(i)));
    return out;
  };
  const int ghost_layer = up_ < 0 ? 0 : slabs_.first[up_];
  lay_out(grains(slabs_.first[rank_], slabs_.first[rank_ + 1]), grains(ghost_layer, up_ < 0 ? 0 : ghost_layer + 1));
}

void SlabBackend::lay_out(const std::vector<Grain>& own, const std::vector<Grain>& ghosts) {
  owned_ = own.size();
  ghosts_ = ghosts.size();
  // Around a periodic axis the last slab's ghosts are layer 0's grains, which precede its own.
  const bool ghosts_first = up_ >= 0 && slabs_.first[up_] < slabs_.first[rank_];
  own_ = ghosts_first ? ghosts_ : 0;
  ghost_ = ghosts_first ? 0 : owned_;
  local_.resize(owned_ + ghosts_);
  for (std::size_t k = 0; k < owned_; ++k) local_.set(own_ + k, own[k]);
  for (std::size_t k = 0; k < ghosts_; ++k) local_.set(ghost_ + k, ghosts[k]);
  build_list();
  // The ghosts lie in another layer than the slab's first, so the grid's count of that layer is the
  // slab's own.
  const int first_layer = slabs_.first[rank_];
  first_ = static_cast<std::size_t>(grid_.layer_first(first_layer + 1) - grid_.layer_first(first_layer));
}

void SlabBackend::build_list() {
  const std::size_t n = local_.p.size();
  local_pairs(grid_, list_, n, local_.rx.data(), local_.ry.data(), local_.rz.data(), local_.p.radius.data(), own_,
              owned_, pairs_);
  // The list's blocks, cut where the CPU backend cuts them: at even shares of all ranks' regular
  // pairs, which follow one another in rank order; the wrapping pairs (the last rank's) the last block.
  const std::int64_t regular = static_cast<std::int64_t>(pairs_.regular);
  const std::size_t total = static_cast<std::size_t>(ranks::sum(regular));
  const std::size_t before = static_cast<std::size_t>(ranks::sum_before(regular));
  const bool wrap = grid_.layers().wrap;
  const int nblocks = block_count_ - (wrap ? 1 : 0);
  const std::vector<std::size_t> cuts = block_cuts(total, nblocks);
  pair_block_.resize(pairs_.i.size());
  for (std::size_t k = 0; k < pairs_.i.size(); ++k)
    pair_block_[k] = k < pairs_.regular ? block_of(cuts, before + k) : nblocks;
}

void SlabBackend::exchange_ghosts() {
  std::vector<Moving> out(first_);
  const Particles& p = local_.p;
  for (std::size_t k = 0; k < first_; ++k) {
    const std::size_t i = own_ + k;
    out[k] = {p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i]};
  }
  const std::vector<Moving> in = exchange_at_most(out, down_, up_, motions_tag, ghosts_);
  if (down_ >= 0) sent_.step_bytes += static_cast<double>(out.size() * sizeof(Moving));
  if (in.size() != ghosts_) throw std::logic_error("slab backend: the ghosts' count changed between list builds");
  Particles& q = local_.p;
  for (std::size_t k = 0; k < ghosts_; ++k) {
    const std::size_t i = ghost_ + k;
    const Moving& m = in[k];
    q.x[i] = m.x; q.y[i] = m.y; q.z[i] = m.z; q.vx[i] = m.vx; q.vy[i] = m.vy; q.vz[i] = m.vz;
    q.wx[i] = m.wx; q.wy[i] = m.wy; q.wz[i] = m.wz;
  }
}

void SlabBackend::rebuild_slabs() {
  const EngineConfig& cfg = global_.config();
  Particles& p = local_.p;
  // As the CPU backend's sort: the axial positions wrapped first, then each grain's cell.
  // Each grain to the slab of its layer. The global order before the sort is the ranks' orders one
  // after another, so a slab's grains in that order are those from the ranks below it, in their
  // order, then its own, then those from above: the order in which they arrive, by source rank.
  const int n = slabs_.ranks(), per_layer = grid_.rows().count * grid_.bins().count;
  const PeriodicAxis axis{cfg.drum_length};
  std::vector<std::vector<Grain>> to(static_cast<std::size_t>(n));
  std::int64_t crossed = 0, wrapped = 0;
  for (std::size_t i = own_; i < own_end(); ++i) {
    const double z = cfg.periodic ? axis.wrap(p.z[i]) : p.z[i];
    const bool wraps = z != p.z[i];
    p.z[i] = z;
    const int r = slabs_.owner(grid_.cell_of(p.x[i], p.y[i], p.z[i]) / per_layer);
    crossed += r != rank_;
    wrapped += r != rank_ && wraps;
    to[static_cast<std::size_t>(r)].push_back(record(local_.p, local_.rx, local_.ry, local_.rz, i));
  }
  crossed_ += ranks::sum(crossed);
  wrapped_ += ranks::sum(wrapped);
  std::vector<int> send_counts(n), send_at(n), recv_counts(n), recv_at(n);
  std::vector<Grain> out;
  for (int r = 0; r < n; ++r) {
    send_at[r] = static_cast<int>(out.size() * sizeof(Grain));
    send_counts[r] = static_cast<int>(to[r].size() * sizeof(Grain));
    out.insert(out.end(), to[r].begin(), to[r].end());
  }
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  sent_.rebuild_bytes += static_cast<double>((out.size() - to[static_cast<std::size_t>(rank_)].size()) * sizeof(Grain));
  int bytes = 0;
  for (int r = 0; r < n; ++r) {
    recv_at[r] = bytes;
    bytes += recv_counts[r];
  }
  std::vector<Grain> arrived(static_cast<std::size_t>(bytes) / sizeof(Grain));
  MPI_Alltoallv(out.data(), send_counts.data(), send_at.data(), MPI_BYTE, arrived.data(), recv_counts.data(),
                recv_at.data(), MPI_BYTE, MPI_COMM_WORLD);
  // Sorted by cell, stably (CellGrid's counting sort of the grains in that order), and their
  // positions the build's.
  const std::size_t m = arrived.size();
  std::vector<double> x(m), y(m), z(m);
  for (std::size_t k = 0; k < m; ++k) {
    x[k] = arrived[k].x;
    y[k] = arrived[k].y;
    z[k] = arrived[k].z;
  }
  SpinBarrier barrier;
  grid_.sort(Team{0, 1, barrier}, m, x.data(), y.data(), z.data());
  std::vector<Grain> own(m);
  for (std::size_t k = 0; k < m; ++k) {
    own[k] = arrived[static_cast<std::size_t>(grid_.order()[k])];
    own[k].rx = own[k].x; own[k].ry = own[k].y; own[k].rz = own[k].z;
  }
  const int first_layer = slabs_.first[rank_];
  const std::size_t first = static_cast<std::size_t>(grid_.layer_first(first_layer + 1) - grid_.layer_first(first_layer));
  const std::vector<Grain> first_grains(own.begin(), own.begin() + static_cast<std::ptrdiff_t>(first));
  lay_out(own, exchange(first_grains, down_, up_, ghosts_tag));
  if (down_ >= 0) sent_.rebuild_bytes += static_cast<double>(first_grains.size() * sizeof(Grain));
}

SlabBackend::BlockSums SlabBackend::exchange_block_sums() {
  // The ghosts' sums of each block (the pairs' -F on them, from zero in list order), for their
  // owner: the block's number, then a sum per ghost. Blocks in increasing order, as the pairs.
  std::vector<int> sent_blocks;
  std::vector<plain::Sum> sent;
  for (const Touch& t : touch_) {
    const std::size_t g = static_cast<std::size_t>(t.j);
    if (g < ghost_ || g >= ghost_ + ghosts_) continue;
    if (sent_blocks.empty() || sent_blocks.back() != t.block) {
      sent_blocks.push_back(t.block);
      sent.resize(sent.size() + ghosts_);
    }
    plain::add_on_j(sent[sent.size() - ghosts_ + (g - ghost_)], t.f);
  }
  std::vector<double> message;
  for (std::size_t b = 0; b < sent_blocks.size(); ++b) {
    message.push_back(sent_blocks[b]);
    for (std::size_t g = 0; g < ghosts_; ++g) {
      const plain::Sum& a = sent[b * ghosts_ + g];
      message.insert(message.end(), {a.fx, a.fy, a.fz, a.tx, a.ty, a.tz});
    }
  }
  // The rank below's for this slab's first layer, in the same form.
  const std::size_t chunk = 1 + 6 * first_;
  const std::vector<double> in =
      exchange_at_most(message, up_, down_, partials_tag, static_cast<std::size_t>(block_count_) * chunk);
  sent_.step_bytes += static_cast<double>(message.size() * sizeof(double));
  if (in.size() % chunk != 0)
    throw std::logic_error("slab backend: the block sums of a slab's first layer do not match its grains");
  BlockSums got;
  for (std::size_t at = 0; at < in.size(); at += chunk) {
    got.blocks.push_back(static_cast<int>(in[at]));
    for (std::size_t g = 0; g < first_; ++g) {
      const double* v = &in[at + 1 + 6 * g];
      got.sums.push_back({v[0], v[1], v[2], v[3], v[4], v[5]});
    }
  }
  return got;
}

void SlabBackend::forces() {
  const EngineConfig& cfg = global_.config();
  const Particles& p = local_.p;
  const std::size_t n = p.size();
  const kernel::PairLaw law = global_.pair_law();
  ContactStats stats;
  // The touching pairs' forces, in list order: each thread's a contiguous part of the list, joined in
  // thread order (a pair's force does not depend on who evaluates it; the sums below are serial).
  const std::size_t np = pairs_.i.size();
  by_thread_.resize(static_cast<std::size_t>(omp_get_max_threads()));
  std::size_t used = 1;
#pragma omp parallel if (np >= parallel_pairs)
  {
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num()), nt = static_cast<std::size_t>(omp_get_num_threads());
    if (t == 0) used = nt;
    std::vector<Touch>& mine = by_thread_[t];
    mine.clear();
    for (std::size_t k = np * t / nt; k < np * (t + 1) / nt; ++k) {
      Touch c{pair_block_[k], pairs_.i[k], pairs_.j[k], {}};
      if (plain::pair_force(p, law, cfg.periodic, c.i, c.j, nullptr, c.f)) mine.push_back(c);
    }
  }
  touch_.clear();
  for (std::size_t t = 0; t < used; ++t) touch_.insert(touch_.end(), by_thread_[t].begin(), by_thread_[t].end());
  for (const Touch& t : touch_) {
    ++stats.contacts;
    stats.max_overlap = std::max(stats.max_overlap, t.f.overlap);
  }
  const BlockSums got = exchange_block_sums();
  // Each own grain: its weight, then block by block the block's sums (from the rank below's, for the
  // first layer, else from zero) over its own pairs, then the walls.
  sum_.resize(n);
  block_.resize(n);
  for (std::size_t i = own_; i < own_end(); ++i) sum_[i] = plain::weight(cfg, p.species[i]);
  std::size_t next_touch = 0, next_got = 0;
  while (next_touch < touch_.size() || next_got < got.blocks.size()) {
    const int b = std::min(next_touch < touch_.size() ? touch_[next_touch].block : block_count_,
                           next_got < got.blocks.size() ? got.blocks[next_got] : block_count_);
    std::fill(block_.begin() + static_cast<std::ptrdiff_t>(own_), block_.begin() + static_cast<std::ptrdiff_t>(own_end()),
              plain::Sum{});
    if (next_got < got.blocks.size() && got.blocks[next_got] == b) {
      std::copy_n(got.sums.begin() + static_cast<std::ptrdiff_t>(next_got * first_), first_,
                  block_.begin() + static_cast<std::ptrdiff_t>(own_));
      ++next_got;
    }
    for (; next_touch < touch_.size() && touch_[next_touch].block == b; ++next_touch) {
      const Touch& t = touch_[next_touch];
      plain::add_on_i(block_[static_cast<std::size_t>(t.i)], t.f);
      const std::size_t j = static_cast<std::size_t>(t.j);
      if (j >= own_ && j < own_end()) plain::add_on_j(block_[j], t.f);
    }
    for (std::size_t i = own_; i < own_end(); ++i) plain::add_into(sum_[i], block_[i]);
  }
  const DrumWalls walls =
      drum_walls(cfg.table, cfg.drum_radius, cfg.drum_length, cfg.periodic, cfg.caps_rotate, global_.omega());
  Particles& q = local_.p;
  for (std::size_t i = own_; i < own_end(); ++i) {
    plain::paper_walls(walls, q, i, sum_[i], stats);
    const plain::Sum& f = sum_[i];
    q.fx[i] = f.fx; q.fy[i] = f.fy; q.fz[i] = f.fz; q.tx[i] = f.tx; q.ty[i] = f.ty; q.tz[i] = f.tz;
  }
  // The largest overlap over all ranks at every step, for advance's limit; the contacts at the end
  // of the call (count_contacts), which is when contact_stats() is read.
  contacts_ = stats.contacts;
  stats_ = {stats.contacts, ranks::max(stats.max_overlap)};
}

void SlabBackend::count_contacts() { stats_.contacts = ranks::sum(contacts_); }

void SlabBackend::gather() {
  std::vector<Grain> own(owned_);
  for (std::size_t k = 0; k < owned_; ++k) own[k] = record(local_.p, local_.rx, local_.ry, local_.rz, own_ + k);
  const int n = slabs_.ranks(), bytes = static_cast<int>(own.size() * sizeof(Grain));
  std::vector<int> counts(n), at(n);
  MPI_Allgather(&bytes, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  int total = 0;
  for (int r = 0; r < n; ++r) {
    at[r] = total;
    total += counts[r];
  }
  std::vector<Grain> all(static_cast<std::size_t>(total) / sizeof(Grain));
  MPI_Allgatherv(own.data(), bytes, MPI_BYTE, all.data(), counts.data(), at.data(), MPI_BYTE, MPI_COMM_WORLD);
  ++sent_.gathers;
  sent_.gather_bytes += static_cast<double>(bytes) * (n - 1);
  // The slabs follow one another in the global order of the last build.
  Local whole;
  whole.resize(all.size());
  for (std::size_t k = 0; k < all.size(); ++k) whole.set(k, all[k]);
  if (!global_.restore(std::move(whole.p), std::move(whole.rx), std::move(whole.ry), std::move(whole.rz),
                       global_.step_count()))
    throw std::logic_error("slab backend: the gathered slabs are not in the order of their list build");
  if (static_cast<std::size_t>(ranks::sum(static_cast<std::int64_t>(pairs_.i.size()))) != global_.pair_count())
    throw std::logic_error("slab backend: the slabs' pair lists do not make up the whole drum's");
}

void SlabBackend::compute_forces() {
  if (global_.rebuild_requested()) global_.rebuild();
  scatter();
  forces();
  count_contacts();
  gather();
}

Advanced SlabBackend::advance(std::int64_t steps, double max_overlap) {
  Advanced out;
  if (steps <= 0) return out;
  if (global_.reference_x().size() != global_.particles().size()) global_.rebuild();
  bool requested = global_.rebuild_requested();
  scatter();
  const double h = 0.5 * global_.dt(), dt = global_.dt(), half_skin = 0.5 * global_.config().skin;
  for (std::int64_t s = 0; s < steps; ++s) {
    plain::kick(local_.p, h, own_, own_end());
    const double d2 = ranks::max(plain::drift(local_.p, dt, local_.rx.data(), local_.ry.data(), local_.rz.data(),
                                              own_, own_end()));
    // A pair can close by the sum of both grains' displacements: rebuild at half the skin.
    if (d2 > half_skin * half_skin || requested) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      rebuild_slabs();
      rebuild_time_.wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      rebuild_time_.cpu += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      requested = false;
      ++rebuilds_;
      ++sent_.rebuilds;
    } else {
      exchange_ghosts();
    }
    forces();
    plain::kick(local_.p, h, own_, own_end());
    global_.set_step_count(global_.step_count() + 1);
    ++out.steps;
    ++sent_.steps;
    // A NaN (compares false) is kept: it is above any limit.
    if (!std::isnan(out.max_overlap) && !(stats_.max_overlap <= out.max_overlap)) out.max_overlap = stats_.max_overlap;
    // Over the limit: one step more, then the run ends.
    if (s + 1 < steps && !(stats_.max_overlap <= max_overlap)) steps = s + 2;
  }
  count_contacts();
  gather();
  return out;
}

int SlabBackend::threads() const { return omp_get_max_threads(); }

SlabBackend::Traffic SlabBackend::traffic() const {
  double bytes[3] = {sent_.step_bytes, sent_.rebuild_bytes, sent_.gather_bytes};
  MPI_Allreduce(MPI_IN_PLACE, bytes, 3, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return {sent_.steps, sent_.rebuilds, sent_.gathers, bytes[0], bytes[1], bytes[2]};
}

std::unique_ptr<Backend> make_slab_backend(EngineConfig config) { return std::make_unique<SlabBackend>(std::move(config)); }

}  // namespace drumseg::dem
