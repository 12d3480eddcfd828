// The CPU backend (dem/engine.hpp's Backend): the grains in a rotating drum stepped on the CPU's
// threads and SIMD units.
//
// Layout: structure of arrays, re-sorted by neighbour cell at every list rebuild so that the
// pair loop walks memory in order; the pair loop reads packed records of the positions and motions,
// one per grain (dem/pair_kernel.hpp), which inside advance() are the state: the per-grain pass
// kicks and drifts them; a rebuild sorts them with the arrays of positions, radii and masses, and
// the other arrays are brought up to date at the end of a run of steps. Forces are summed
// deterministically for any thread count:
// the pair list is cut into a number of blocks fixed by the drum, each with its own force buffer
// over the particle range it touches, and the buffers are added in block order.
#pragma once

#include "dem/block_plan.hpp"
#include "dem/cell_grid.hpp"
#include "dem/engine.hpp"
#include "dem/pair_kernel.hpp"
#include "dem/pair_list.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace drumseg::dem {

class CpuBackend final : public Backend {
public:
  explicit CpuBackend(EngineConfig config);
  std::unique_ptr<Backend> clone() const override { return std::make_unique<CpuBackend>(*this); }
  const char* name() const override { return "cpu"; }

  // The calls of Backend, documented at Engine (dem/engine.hpp).
  void add(Species s, double x, double y, double z, std::int64_t id) override;
  Particles& particles() override { return p_; }
  const Particles& particles() const override { return p_; }
  const EngineConfig& config() const override { return cfg_; }
  void set_omega(double omega) override { omega_ = omega; }
  double omega() const override { return omega_; }
  double dt() const { return cfg_.table.dt; }
  std::int64_t step_count() const override { return step_; }
  void set_step_count(std::int64_t s) override { step_ = s; }
  // Between two steps the closing half kick of the one and the opening half kick and drift of the
  // next are one pass over the grains, not two.
  Advanced advance(std::int64_t steps, double max_overlap) override;
  void compute_forces() override;
  void request_rebuild() override { force_rebuild_ = true; }
  void rebuild() override;
  bool restore(Particles p, std::vector<double> ref_x, std::vector<double> ref_y, std::vector<double> ref_z,
               std::int64_t step) override;
  const std::vector<double>& reference_x() const override { return ref_x_; }
  const std::vector<double>& reference_y() const override { return ref_y_; }
  const std::vector<double>& reference_z() const override { return ref_z_; }
  const ContactHistory& history() const override { return history_; }
  void set_history(ContactHistory h) override { history_ = std::move(h); }
  Energy energy() const override;
  std::string describe_worst_contact() const override;
  ContactStats contact_stats() const override { return stats_; }
  std::int64_t rebuild_count() const override { return rebuilds_; }
  Elapsed rebuild_time() const override { return rebuild_time_; }
  std::size_t pair_count() const override { return pairs_.size(); }
  int threads() const override;

  // The CPU schedule's own, for its tests and benchmarks.
  // Blocks of the pair list whose buffer was a ring in the last pass (EngineConfig::ring_slots).
  int ring_blocks() const { return ring_blocks_; }
  // Whether the passes run on all threads (else on one): drums of 1,024 grains or more and at
  // least 5 cell layers, under a law without per-contact state, unless single_threaded().
  bool parallel() const;
  // Whether the grains are sorted in the transverse order (EngineConfig::GridOrder).
  bool transverse() const { return grid_.transverse(); }

  // What the serial reference backend (dem/serial_backend.hpp) reuses of this one: the cell grid,
  // the pair list and its blocks, built on one thread, so that it sums each grain's forces in this
  // backend's order. Its own loops read the list and write the grains.
  void single_threaded() { one_thread_ = true; }
  bool rebuild_requested() const { return force_rebuild_; }
  const std::vector<std::int32_t>& pair_i() const { return pairs_.i(); }
  const std::vector<std::int32_t>& pair_j() const { return pairs_.j(); }
  // The pairs [begin, end) of the list of each block, in block order: a grain's force is gravity,
  // then each block's pairs summed on their own, in list order, and added in block order, then the
  // walls.
  struct PairRange {
    std::size_t begin, end;
  };
  std::vector<PairRange> block_ranges() const;
  ContactHistory& springs() { return history_; }
  // The pair law's coefficients by the pair's kind (kernel::PairLaw).
  kernel::PairLaw pair_law() const;
  // The cell grid of the last sort (the slab backend cuts the grains into slabs by its layers).
  const CellGrid& grid() const { return grid_; }

private:
  // Steps' forces and the passes that close them, in one parallel region. Each thread runs its
  // blocks of the pair list in order, putting the pairs' forces into the block buffers, and closes
  // each grain of its range as soon as no block left to run can read it or add to it (the grains
  // of a block's earlier chunks, while the block runs on): the grain's buffers are added to its
  // force in block order, then the walls', and then, by `Close`, nothing more, the closing half
  // kick, or that and the next step's opening half kick, drift and records. A grain is so closed
  // while its records and slots are still in cache: at 2e5 grains they were fetched from memory
  // again by a pass of their own. A thread runs first its blocks that reach other threads' grains,
  // and closes the grains that other threads' blocks reach at the end of its sweep, once those
  // blocks have run; the step's sums wait for a barrier.
  enum class Close { none, kick, kick_and_drift };
  // Steps of advance() taken by forces_and_close, which runs them in one parallel region until the
  // last (`steps`, cut short by the overlap limit) or a list rebuild is due.
  struct Run {
    std::int64_t done = 0, steps = 1;
    double overlap_limit = std::numeric_limits<double>::infinity();
    double max_overlap = 0;  // the largest of the steps' largest overlaps (a NaN kept)
    double max_d2 = 0;       // after the last step's drift, as kick_and_drift's (see travel)
    // A bound on every grain's displacement since the last build, and on any grain's move in the
    // last step. Where the bound shows every grain within the rebuild's displacement, a step need not
    // read the build's positions: its max_d2 is then 0, and no rebuild is due either way.
    double travel = 0, last_travel = 0;
  };
  // With Close::none, one pass of forces and sums, no step taken; else steps closed by kick_and_drift,
  // the last by kick.
  void forces_and_close(Close close, Run& run);
  template <bool Periodic> void forces_and_close(Close close, Run& run);
  // What a pass's threads share, and one thread's sweep of it: its blocks, its grains and the step's
  // sums (engine.cpp).
  struct Pass;
  template <bool Periodic> class Sweep;
  using Block = BlockPlan::Block;
  using Window = BlockPlan::Window;
  using SlotMap = BlockPlan::SlotMap;
  // One block of the pair list; `reach(g)` before each chunk of its near pairs, with g past the
  // last grain that its pairs and the next chunk's read, and `chunk_done(i)` after each chunk but the
  // last, with i the first grain of the rest (none below it is read or added to by the rest).
  // `spring`: the spring law's state for the pass (nullptr under the other laws).
  template <bool Periodic, class Reach, class ChunkDone>
  void block_forces(int block, const SlotMap& map, const kernel::PairLaw& law, const SpringStep* spring,
                    bool refresh_near, Reach&& reach, ChunkDone&& chunk_done);
  // The opening half kick and drift of a step not preceded by one, which sets the run's max_d2 (the
  // largest squared displacement since the last build, measured) and travel bounds.
  void kick_and_drift(Run& run);
  // After a drift: whether the list must be rebuilt (and whether the near list is due).
  bool list_due(double max_d2);
  // Whether, from the largest squared displacement since the last build, the list must be rebuilt.
  bool rebuild_due(double max_d2) const;
  // A bound on any grain's move in a step: the fastest one's dt |v| (max_v2 its squared speed).
  double step_travel(double max_v2) const { return cfg_.table.dt * std::sqrt(max_v2); }
  // A displacement bound `travel` plus a step's `move`, with room for the drift's rounding (half an
  // ulp of each coordinate, drift_rounding_) and the bound's own.
  double travelled(double travel, double move) const { return (travel + move) * (1 + 1e-9) + drift_rounding_; }
  // Whether a displacement bound keeps every grain within the rebuild's displacement, with room for
  // the rounding of the measured squares.
  bool within_build(double travel) const { return travel < 0.5 * cfg_.skin * (1 - 1e-9); }
  // The region a rebuild's phases run in, on its Team (dem/engine_parts.hpp). The phases below that
  // take a Team are called by every thread of one.
  template <class Phases>
  void in_team(Phases&& phases);
  // Sorts the grains by cell. `columns`: the arrays of velocities, spins and forces are the grains'
  // and are sorted too (outside advance()); else the records are sorted instead, and those arrays,
  // stale inside advance(), are left as they are: the run's last closing kick writes them all.
  void sort_by_cell(const Team& team, bool columns);
  // The list, the reference positions and the blocks, from the sorted arrays' positions.
  void build_lists(const Team& team);
  // The positions of a build, copied as the reference positions.
  void set_reference(const Team& team, const double* x, const double* y, const double* z);
  // The block plan of the list and the blocks' tallies, from the reference positions.
  void plan_blocks(const Team& team);
  // The records of grains [i0, i1) from the arrays, or of all of them.
  void pack_range(std::int64_t i0, std::int64_t i1);
  void pack_all(const Team& team);
  // Inside advance() the records are the grains' positions and motions: the drifts write them
  // alone; a rebuild copies their positions to the arrays and sorts them (rebuild_from_records), and
  // the last step's closing kick writes the arrays (store_columns: a piece's columns, at grain i0).
  void store_columns(const kernel::GrainColumns& c, std::int64_t i0, std::int64_t count);
  // A rebuild inside advance(): the drifts since its start wrote the records alone. Their positions
  // are copied to the arrays, and the records sorted with the arrays the rebuild reads (the positions,
  // radii, inverse masses); unpacking, sorting and packing every array had been ~400 bytes a grain
  // of memory traffic per rebuild.
  void rebuild_from_records();
  // Either rebuild, timed: `columns` as for sort_by_cell.
  void rebuild(bool columns);

  EngineConfig cfg_;
  Particles p_;
  // The spring law's springs (dem/contact_history.hpp), sized at each rebuild, sorted with the grains.
  // Under that law the passes run on one thread: the springs a grain owns are written by its pairs,
  // which the threads' blocks share.
  ContactHistory history_;
  bool one_thread_ = false;  // single_threaded()
  double omega_ = 0;
  std::int64_t step_ = 0;
  bool force_rebuild_ = true;
  std::int64_t rebuilds_ = 0;
  Elapsed rebuild_time_;
  ContactStats stats_;

  CellGrid grid_;  // re-sorted, and transversely re-laid, at each rebuild
  std::vector<double> ref_x_, ref_y_, ref_z_;

  PairList pairs_;  // rebuilt with the grid
  BlockPlan plan_;  // and the list's blocks
  // The most a drift's rounding moves a grain: half an ulp of each coordinate, which stay within the
  // drum's radius and length and a skin.
  double drift_rounding_ = 0;
  int ring_blocks_ = 0;
  // The pair loop's copy of the grains' positions, radii, velocities and spins, packed (see
  // dem/pair_kernel.hpp): written wherever those change before a force pass (the drift passes,
  // the sort, compute_forces), read only by the pair loop.
  std::vector<kernel::Position> pos_;
  std::vector<kernel::Motion> mot_;
  std::vector<double> species_value_;  // the grains' species as the records hold them (pack_range)
  std::vector<kernel::Position> pos_scratch_;  // the records' sort (rebuild_from_records)
  std::vector<kernel::Motion> mot_scratch_;
  std::vector<std::int64_t> block_contacts_;
  std::vector<double> block_overlap_;
  // Grains [lo, hi), which a thread's sweep leaves for its end (forces_and_close).
  struct Range {
    std::int64_t lo, hi;
  };
  std::vector<unsigned char> species_scratch_;
  std::vector<std::int64_t> id_scratch_;
  std::vector<std::int32_t> label_scratch_;
  std::vector<std::vector<double>> scratch_d_;  // one per permuted array
};

// Number of pair blocks at most (16 of pairs between neighbours and one of pairs wrapping a periodic
// axis). A drum's count depends on its cell layers alone, so the summation order never depends on
// the thread count.
inline constexpr int force_blocks = 17;

}  // namespace drumseg::dem
