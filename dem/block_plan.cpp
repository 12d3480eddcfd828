// The block plan (dem/block_plan.hpp): the pair list cut into blocks between neighbours (and the
// block of pairs that wrap a periodic axis), their windows and buffers, the grains at the rim, and
// each block's slot map (a buffer as long as its window, or a ring) for a pass's owners.
#include "dem/block_plan.hpp"

#include "dem/engine_parts.hpp"

#include <algorithm>
#include <limits>
#include <vector>

namespace drumseg::dem {

BlockPlan::BlockPlan(const EngineConfig& cfg)
    : drum_radius_(cfg.drum_radius), skin_(cfg.skin), ring_slots_(cfg.ring_slots) {}

void CpuBackend::plan_blocks(const Team& team) {
  plan_.plan(team, grid_, pairs_, p_.size(), ref_x_.data(), ref_y_.data(), p_.radius.data());
  if (!team.lead()) return;
  const std::size_t block_count = plan_.blocks().size();
  block_contacts_.assign(block_count, 0);
  block_overlap_.assign(block_count, 0.0);
}

void BlockPlan::plan(const Team& team, const CellGrid& grid, PairList& pairs, std::size_t grains, const double* x,
                     const double* y, const double* radius) {
  team.sync();  // the list, and the reference positions, whole
  if (team.lead()) cut(grid, pairs);
  team.sync();
  // The grain ranges of each block's i and j, in parallel (a pass over the list); the windows
  // then follow one another in block order.
  const int block_count = static_cast<int>(blocks_.size());
  const std::vector<std::int32_t> &pair_i = pairs.i(), &pair_j = pairs.j();
  for (int b = block_count * team.t / team.nt; b < block_count * (team.t + 1) / team.nt; ++b) {
    const std::int32_t n = static_cast<std::int32_t>(grains);
    Span sp{n, 0, n, 0, 0, 0};
    for (std::size_t k = blocks_[b].pair_begin; k < blocks_[b].pair_end; ++k) {
      sp.lo_i = std::min(sp.lo_i, pair_i[k]);
      sp.hi_i = std::max(sp.hi_i, pair_i[k] + 1);
      sp.lo_j = std::min(sp.lo_j, pair_j[k]);
      sp.hi_j = std::max(sp.hi_j, pair_j[k] + 1);
      sp.ahead = std::max(sp.ahead, pair_j[k] - pair_i[k]);
      sp.behind = std::max(sp.behind, pair_i[k] - pair_j[k]);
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
  pairs.reset_near(block_count);
  plan_rim(grains, x, y, radius);
}

std::vector<CpuBackend::PairRange> CpuBackend::block_ranges() const {
  std::vector<PairRange> out;
  for (const Block& b : plan_.blocks()) out.push_back({b.pair_begin, b.pair_end});
  return out;
}

void BlockPlan::cut(const CellGrid& grid, PairList& pairs) {
  // Pairs that wrap around periodic layers touch both ends of the particle order; they go to a last
  // block of their own so the other blocks keep compact buffer ranges. (Pairs that wrap around
  // periodic rows stay in their layer, and in their blocks.)
  const std::size_t np = pairs.size();
  std::size_t regular = np;
  // Only the last layer's grains reach a layer wrapped to z = 0 (their j then sit before them): the
  // list's tail from its first such i is split, the rest of it left where it is (a serial pass over
  // the whole list would be a serial share of every rebuild).
  if (grid.layers().wrap) regular = pairs.wrap_to_end(grid.layer_first(grid.layers().count - 1));
  const std::vector<std::int32_t>& pair_i = pairs.i();
  // Transverse layers hold ~8 times a run B layer's grains: blocks of two layers have windows of too
  // many slots a grain, so they count half their layers.
  const int block_count = block_count_for(grid.transverse() ? grid.layers().count / 2 : grid.layers().count, grid.layers().wrap);
  const int nblocks = block_count - (grid.layers().wrap ? 1 : 0);
  blocks_.assign(block_count, Block{});
  spans_.resize(static_cast<std::size_t>(block_count));
  std::vector<std::size_t> cut(static_cast<std::size_t>(nblocks) + 1);
  for (int b = 0; b <= nblocks; ++b) cut[b] = regular * b / nblocks;
  if (grid.transverse()) {
    // A transverse layer holds the bed's whole depth and length (~250 of 2,000 grains), and a block's
    // pairs reach the layer after its last. The middle cut is the start of the layer where
    // place_layers put two threads' meeting, the others the layer starts nearest to even shares of
    // the pairs on either side of it: the next thread's first layer is then all that a thread's last
    // block reaches of its grains (2,000 grains on 2 threads: 255 grains where the threads meet,
    // against 509 cut evenly).
    std::vector<std::size_t> starts(static_cast<std::size_t>(grid.layers().count));
    for (int k = 0; k < grid.layers().count; ++k)
      starts[k] = static_cast<std::size_t>(
          std::lower_bound(pair_i.begin(), pair_i.begin() + static_cast<std::ptrdiff_t>(regular), grid.layer_first(k)) -
          pair_i.begin());
    const int mid = nblocks / 2;
    cut[mid] = starts[static_cast<std::size_t>(std::clamp(grid.meet_layer(), 0, grid.layers().count - 1))];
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
  if (grid.layers().wrap) {
    blocks_.back().pair_begin = regular;
    blocks_.back().pair_end = np;
  }
}

void BlockPlan::plan_rim(std::size_t grains, const double* x, const double* y, const double* r) {
  // A grain moves less than half a skin before the next build: it cannot reach the cylinder if its
  // distance from the axis at this build, plus that and its radius, is inside it (with a margin for
  // the rounding).
  const double limit = drum_radius_ * (1 - 1e-9) - 0.5 * skin_;
  const std::int32_t n = static_cast<std::int32_t>(grains);
  rim_.clear();
  for (std::int32_t g = 0; g < n; ++g) {
    const double inside = limit - r[g];  // the largest distance from the axis not at the rim
    if (inside <= 0 || x[g] * x[g] + y[g] * y[g] >= inside * inside) rim_.push_back(g);
  }
}

int BlockPlan::map_slots(const int* owner, int nt, SlotMap* map) {
  const int nb = static_cast<int>(blocks_.size());
  const std::int32_t w = ring_slots_;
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

void BlockPlan::size_rings(std::size_t threads) {
  const std::size_t size = 2 * threads * (static_cast<std::size_t>(ring_slots_) + buffer_gap);
  if (rings_.size() < size) rings_.assign(size, kernel::Slot{});
}

}  // namespace drumseg::dem
