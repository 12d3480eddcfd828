// The engine's internal parts, shared by its source files and by no one else: the spinning barrier,
// the threads' grain ranges, the schedule's tuning constants, the write-back hint and the rebuild's
// thread team (Team, CpuBackend::in_team). cpu_backend.cpp holds the grains, steps and checkpoints,
// cell_grid.cpp the cell grid, neighbour_list.cpp the grains' sort and the pair list, block_plan.cpp
// the blocks of the list and their buffers, sweep.cpp the per-grain pass and the threads' sweep of a
// step (docs/ARCHITECTURE.md).
#pragma once

#include "dem/cpu_backend.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <thread>

#if defined(__CLWB__)
#include <immintrin.h>
#endif

namespace drumseg::dem {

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

inline int block_count_for(int layers, bool periodic) {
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
struct Team {
  int t, nt;
  SpinBarrier& barrier;
  bool lead() const { return t == 0; }
  void sync() const {
    if (nt > 1) barrier.wait(nt);
  }
};

template <class Phases>
void CpuBackend::in_team(Phases&& phases) {
  SpinBarrier barrier;
#pragma omp parallel if (parallel())
  {
    const Team team{omp_get_thread_num(), omp_get_num_threads(), barrier};
    phases(team);
  }
}

}  // namespace drumseg::dem
