// The slab decomposition's arithmetic (dem/slab_plan.hpp), on which the slab backend's bitwise
// equality with the CPU backend rests, checked against the CPU backend's own grid, list and blocks:
// the slabs' cuts and neighbours; the blocks' cuts; the ranks' lists, joined in rank order, are the
// whole drum's list; and grains sent to the slabs of their layers, by source rank, then sorted in
// each slab, are in the whole drum's sorted order.
#include "dem/cpu_backend.hpp"
#include "dem/engine_parts.hpp"
#include "dem/fill.hpp"
#include "dem/slab_plan.hpp"
#include "dem/walls.hpp"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>
#include <vector>

using namespace drumseg::dem;

namespace {

// The tiny scene's grains, filled and scattered along the drum, sorted and listed on one thread; the
// periodic drum longer than its diameter, so that it is sorted in the axial order (6 cell layers).
CpuBackend drum(bool periodic) {
  const Scene s = load_scene(DRUMSEG_SOURCE_DIR "/tests/scenes/tiny.toml",
                             {periodic ? "drum.axis=periodic" : "drum.axis=caps",
                              periodic ? "drum.length=0.08" : "drum.length=0.05"});
  Engine filled(engine_config(s));
  insert_grains(filled, s);
  CpuBackend b(engine_config(s));
  b.single_threaded();
  const Particles& p = filled.particles();
  for (std::size_t i = 0; i < p.size(); ++i) b.add(static_cast<Species>(p.species[i]), p.x[i], p.y[i], p.z[i], p.id[i]);
  b.rebuild();
  EXPECT_FALSE(b.transverse());
  return b;
}

TEST(Slabs, CutsWholeLayersEvenlyAndNamesTheRankCountItCannotTake) {
  const Slabs s = cut_slabs(8, 3, false);
  EXPECT_EQ(s.first, (std::vector<int>{0, 2, 5, 8}));
  EXPECT_EQ(s.owner(0), 0);
  EXPECT_EQ(s.owner(1), 0);
  EXPECT_EQ(s.owner(2), 1);
  EXPECT_EQ(s.owner(7), 2);
  EXPECT_EQ(s.up(0), 1);
  EXPECT_EQ(s.up(2), -1);
  EXPECT_EQ(s.down(0), -1);
  const Slabs ring = cut_slabs(8, 3, true);
  EXPECT_EQ(ring.up(2), 0);
  EXPECT_EQ(ring.down(0), 2);
  EXPECT_EQ(cut_slabs(8, 1, true).up(0), -1) << "one rank holds no ghosts";
  try {
    cut_slabs(8, 9, false);
    FAIL() << "9 ranks over 8 layers were accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("9 ranks"), std::string::npos) << e.what();
  }
}

TEST(Slabs, BlockCutsAreTheCpuBackendsBlocks) {
  for (const bool periodic : {false, true}) {
    const CpuBackend b = drum(periodic);
    const std::vector<CpuBackend::PairRange> blocks = b.block_ranges();
    const int nblocks = static_cast<int>(blocks.size()) - (periodic ? 1 : 0);
    ASSERT_EQ(static_cast<int>(blocks.size()), block_count_for(b.grid().layers().count, periodic));
    const std::size_t regular = blocks[static_cast<std::size_t>(nblocks - 1)].end;
    const std::vector<std::size_t> cuts = block_cuts(regular, nblocks);
    for (int k = 0; k < nblocks; ++k) {
      EXPECT_EQ(cuts[k], blocks[k].begin);
      EXPECT_EQ(cuts[k + 1], blocks[k].end);
      if (blocks[k].begin < blocks[k].end) {
        EXPECT_EQ(block_of(cuts, blocks[k].begin), k);
        EXPECT_EQ(block_of(cuts, blocks[k].end - 1), k);
      }
    }
    if (periodic) {
      EXPECT_EQ(blocks.back().end, b.pair_count());
    }
  }
}

// Each rank's list from its slab and ghosts laid out as the slab backend lays them out, in global
// indices: the regular pairs of all ranks in rank order, then the wrapping ones, must be the list.
TEST(Slabs, TheRanksListsJoinedAreTheWholeDrumsList) {
  for (const bool periodic : {false, true}) {
    const CpuBackend b = drum(periodic);
    const CellGrid& g = b.grid();
    const int layers = g.layers().count;
    ASSERT_GE(layers, 3);
    for (int n = 1; n <= 3; ++n) {
      const Slabs s = cut_slabs(layers, n, periodic);
      std::vector<std::int32_t> joined_i, joined_j, wrap_i, wrap_j;
      for (int r = 0; r < n; ++r) {
        // Global indices of the rank's local grains.
        std::vector<std::int32_t> global;
        const auto take = [&](int layer) {
          for (std::int32_t k = g.layer_first(layer); k < g.layer_first(layer + 1); ++k) global.push_back(k);
        };
        const int up = s.up(r);
        const bool ghosts_first = up >= 0 && s.first[up] < s.first[r];
        if (ghosts_first) take(s.first[up]);
        const std::size_t own = global.size();
        for (int l = s.first[r]; l < s.first[r + 1]; ++l) take(l);
        const std::size_t owned = global.size() - own;
        if (up >= 0 && !ghosts_first) take(s.first[up]);
        std::vector<double> x, y, z, radius;
        for (const std::int32_t k : global) {
          x.push_back(b.reference_x()[k]);
          y.push_back(b.reference_y()[k]);
          z.push_back(b.reference_z()[k]);
          radius.push_back(b.particles().radius[k]);
        }
        CellGrid grid(b.config());
        PairList list(b.config());
        LocalPairs mine;
        local_pairs(grid, list, global.size(), x.data(), y.data(), z.data(), radius.data(), own, owned, mine);
        for (std::size_t k = 0; k < mine.i.size(); ++k) {
          auto& to_i = k < mine.regular ? joined_i : wrap_i;
          auto& to_j = k < mine.regular ? joined_j : wrap_j;
          to_i.push_back(global[static_cast<std::size_t>(mine.i[k])]);
          to_j.push_back(global[static_cast<std::size_t>(mine.j[k])]);
        }
      }
      if (periodic) {
        EXPECT_FALSE(wrap_i.empty()) << "the drum must have pairs across its periodic ends";
      }
      joined_i.insert(joined_i.end(), wrap_i.begin(), wrap_i.end());
      joined_j.insert(joined_j.end(), wrap_j.begin(), wrap_j.end());
      EXPECT_EQ(joined_i, b.pair_i()) << n << " ranks, periodic " << periodic;
      EXPECT_EQ(joined_j, b.pair_j()) << n << " ranks, periodic " << periodic;
    }
  }
}

// The stable sort of the whole drum after the grains moved, against the slabs' way: each grain
// sent from its old slab to the slab of its new layer, arriving by source rank in the source's
// order, each slab's grains sorted stably, the slabs joined in rank order.
TEST(Slabs, GrainsSentByLayerAndSortedInTheirSlabAreInTheWholeDrumsOrder) {
  for (const bool periodic : {false, true}) {
    const CpuBackend b = drum(periodic);
    const CellGrid& g = b.grid();
    const Particles& p = b.particles();
    const std::size_t n = p.size();
    // Moved by up to a third of a layer's depth, the periodic drum's across its ends.
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> move(-g.layers().width / 3, g.layers().width / 3);
    const PeriodicAxis axis{b.config().drum_length};
    std::vector<double> x(p.x), y(p.y), z(p.z);
    for (std::size_t k = 0; k < n; ++k) {
      z[k] += move(rng);
      if (periodic) z[k] = axis.wrap(z[k]);
    }
    SpinBarrier barrier;
    const Team team{0, 1, barrier};
    CellGrid whole(b.config());
    whole.sort(team, n, x.data(), y.data(), z.data());
    std::vector<std::int64_t> expected(n);
    for (std::size_t k = 0; k < n; ++k) expected[k] = p.id[static_cast<std::size_t>(whole.order()[k])];
    const int per_layer = whole.rows().count * whole.bins().count;
    int crossed = 0;
    for (int ranks = 2; ranks <= 3; ++ranks) {
      const Slabs s = cut_slabs(g.layers().count, ranks, periodic);
      std::vector<std::vector<std::size_t>> arrived(static_cast<std::size_t>(ranks));
      for (int from = 0; from < ranks; ++from)
        for (std::int32_t k = g.layer_first(s.first[from]); k < g.layer_first(s.first[from + 1]); ++k) {
          const int to = s.owner(whole.cell_of(x[k], y[k], z[k]) / per_layer);
          crossed += to != from;
          arrived[static_cast<std::size_t>(to)].push_back(static_cast<std::size_t>(k));
        }
      std::vector<std::int64_t> joined;
      for (int r = 0; r < ranks; ++r) {
        const std::vector<std::size_t>& mine = arrived[static_cast<std::size_t>(r)];
        std::vector<double> mx, my, mz;
        for (const std::size_t k : mine) {
          mx.push_back(x[k]);
          my.push_back(y[k]);
          mz.push_back(z[k]);
        }
        CellGrid slab(b.config());
        slab.sort(team, mine.size(), mx.data(), my.data(), mz.data());
        for (std::size_t k = 0; k < mine.size(); ++k)
          joined.push_back(p.id[mine[static_cast<std::size_t>(slab.order()[k])]]);
      }
      EXPECT_EQ(joined, expected) << ranks << " ranks, periodic " << periodic;
    }
    EXPECT_GT(crossed, 10) << "grains must cross slab faces";
  }
}

}  // namespace
