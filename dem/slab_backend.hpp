// The slab backend (dem/engine.hpp's Backend): the drum on several MPI ranks (dem/ranks.hpp), cut
// along its axis into slabs of whole cell layers, one a rank, with bitwise the CPU backend's states
// for any number of ranks (docs/ARCHITECTURE.md, "The backend seam").
//
// Between calls every rank holds the whole drum, in the global order of the last list build, in a
// CpuBackend on one thread (`global_`): the facade's calls (particles, energy, a checkpoint's state)
// read it alike on every rank, and what a caller writes there is the next call's start. advance()
// and compute_forces() cut it into the slabs: a rank steps its own grains, in plain loops (those of
// the serial reference backend, dem/plain_forces.hpp), with ghost copies of the next slab's first
// layer (all its own pairs reach), exchanges the ghosts' positions and motions at every step, and at
// a list rebuild (decided alike on every rank, from the largest displacement over all) sends the
// grains that left its slab to their new owners; at the end the slabs are gathered into `global_`.
//
// Each grain's force is summed in the CPU backend's order: its weight, then each block of the global
// pair list (cut at the same global positions, from each rank's count of pairs before it), the
// block's pairs in list order from zero, then the walls. A rank's pairs are a contiguous run of the
// list; a grain of a slab's first layer also takes -F from the pairs of the rank below, which precede
// the owner's in list order, so that rank sends, per block, its sums over them, and the owner goes on
// from those sums (0 + a is a) with its own pairs of the block. The pairs that wrap a periodic axis,
// the last block, are the last rank's, with rank 0's first layer as its ghosts.
//
// Inside a rank the pairs' forces are evaluated on OpenMP's threads, each a contiguous part of the
// list, joined in order; the sums, walls, kicks and drifts are serial.
//
// Not yet: the spring law (its per-contact history would have to cross slabs), the transverse cell
// order (a drum shorter than its diameter), the threads' share of the sums, moving faces for load
// balance.
#pragma once

#include "dem/cpu_backend.hpp"
#include "dem/plain_forces.hpp"
#include "dem/slab_plan.hpp"

#include <memory>
#include <vector>

namespace drumseg::dem {

class SlabBackend final : public Backend {
public:
  // Throws std::invalid_argument, naming the rank count, for what the slabs cannot take (above).
  explicit SlabBackend(EngineConfig config);
  std::unique_ptr<Backend> clone() const override { return std::make_unique<SlabBackend>(*this); }
  const char* name() const override { return "slab"; }

  void add(Species s, double x, double y, double z, std::int64_t id) override { global_.add(s, x, y, z, id); }
  Particles& particles() override { return global_.particles(); }
  const Particles& particles() const override { return global_.particles(); }
  const EngineConfig& config() const override { return global_.config(); }
  void set_omega(double omega) override { global_.set_omega(omega); }
  double omega() const override { return global_.omega(); }
  std::int64_t step_count() const override { return global_.step_count(); }
  void set_step_count(std::int64_t s) override { global_.set_step_count(s); }

  Advanced advance(std::int64_t steps, double max_overlap) override;
  void compute_forces() override;
  void request_rebuild() override { global_.request_rebuild(); }
  // On every rank alike, on the whole drum.
  void rebuild() override { global_.rebuild(); }

  bool restore(Particles p, std::vector<double> ref_x, std::vector<double> ref_y, std::vector<double> ref_z,
               std::int64_t step) override {
    return global_.restore(std::move(p), std::move(ref_x), std::move(ref_y), std::move(ref_z), step);
  }
  const std::vector<double>& reference_x() const override { return global_.reference_x(); }
  const std::vector<double>& reference_y() const override { return global_.reference_y(); }
  const std::vector<double>& reference_z() const override { return global_.reference_z(); }
  const ContactHistory& history() const override { return global_.history(); }
  void set_history(ContactHistory h) override { global_.set_history(std::move(h)); }

  Energy energy() const override { return global_.energy(); }
  std::string describe_worst_contact() const override { return global_.describe_worst_contact(); }
  ContactStats contact_stats() const override { return stats_; }
  std::int64_t rebuild_count() const override { return global_.rebuild_count() + rebuilds_; }
  Elapsed rebuild_time() const override {
    const Elapsed whole = global_.rebuild_time();
    return {whole.wall + rebuild_time_.wall, whole.cpu + rebuild_time_.cpu};
  }
  std::size_t pair_count() const override { return global_.pair_count(); }
  int threads() const override;

  // The ranks, and the grains that moved to another rank's slab at the list rebuilds of advance(),
  // those across the periodic axis's ends among them (sums over all ranks).
  int ranks() const { return slabs_.ranks(); }
  std::int64_t crossed() const { return crossed_; }
  std::int64_t wrapped() const { return wrapped_; }
  // The bytes the ranks sent each other, summed over them: at the steps (the ghosts' positions and
  // motions, the block sums of the ghosts), at the list rebuilds inside advance() (the grains that
  // left their slab, the new ghosts), and in the gathers of the whole drum at the end of each call
  // (each rank's slab, to every other rank). Collective: every rank calls it alike.
  struct Traffic {
    std::int64_t steps = 0, rebuilds = 0, gathers = 0;
    double step_bytes = 0, rebuild_bytes = 0, gather_bytes = 0;
  };
  Traffic traffic() const;

  // A grain's whole record, as it travels between ranks.
  struct Grain {
    double x, y, z, vx, vy, vz, wx, wy, wz, fx, fy, fz, tx, ty, tz, radius, inv_mass, inv_inertia;
    double rx, ry, rz;  // its position at the last list build
    std::int64_t id;
    std::int32_t label;
    unsigned char species;
  };

private:
  // The rank's grains, in the global order: its own slab's and the ghosts (the next slab's first
  // layer; before the own ones where that is layer 0, around a periodic axis), and their positions
  // at the last list build.
  struct Local {
    Particles p;
    std::vector<double> rx, ry, rz;
    void resize(std::size_t n);
    void set(std::size_t i, const Grain& g);
  };
  // Grain i of p, its build position from rx, ry, rz.
  static Grain record(const Particles& p, const std::vector<double>& rx, const std::vector<double>& ry,
                      const std::vector<double>& rz, std::size_t i);
  // A touching pair of the rank's list: its block and its force.
  struct Touch {
    int block;
    std::int32_t i, j;
    plain::PairForce f;
  };

  // The rank's slab and ghosts from `global_`, and its part of the list from their build positions.
  void scatter();
  // The slabs into `global_`, whose list is then the ranks' lists joined.
  void gather();
  // A list rebuild: the grains sent to the slabs of their layers, sorted there, the ghosts sent.
  void rebuild_slabs();
  // The rank's grains laid out from its own (sorted) and its ghosts; then its list.
  void lay_out(const std::vector<Grain>& own, const std::vector<Grain>& ghosts);
  void build_list();
  // The ghosts' positions and motions from the next slab's first layer.
  void exchange_ghosts();
  // The sums of the ghosts' blocks sent to their owner, and the rank below's for this slab's first
  // layer received: per block it sent, the block's number and a sum per grain.
  struct BlockSums {
    std::vector<int> blocks;
    std::vector<plain::Sum> sums;
  };
  BlockSums exchange_block_sums();
  // The forces and torques on the own grains, in the CPU backend's order; stats_'s largest overlap
  // over all ranks, its contacts the rank's own until count_contacts() sums them.
  void forces();
  void count_contacts();
  std::size_t own_end() const { return own_ + owned_; }

  CpuBackend global_;  // the whole drum between calls (single_threaded)
  Slabs slabs_;
  int rank_ = 0, up_ = -1, down_ = -1;
  int block_count_ = 0;  // the CPU backend's (block_count_for), the last one that of the wrapping pairs if periodic
  CellGrid grid_;   // the rank's scratch: its grains' cells
  PairList list_;   // and its list search
  Local local_;
  std::size_t own_ = 0, owned_ = 0, ghost_ = 0, ghosts_ = 0;  // [own_, own_ + owned_), [ghost_, ghost_ + ghosts_)
  std::size_t first_ = 0;  // own grains in the slab's first layer, the first of them
  LocalPairs pairs_;
  std::vector<int> pair_block_;  // per pair of pairs_
  std::vector<Touch> touch_;
  std::vector<std::vector<Touch>> by_thread_;  // the threads' parts of touch_
  std::vector<plain::Sum> sum_, block_;  // per local grain: the force, one block's sums
  ContactStats stats_;
  std::int64_t contacts_ = 0;  // the rank's, at the last forces()
  std::int64_t rebuilds_ = 0;  // inside advance()
  Elapsed rebuild_time_;       // theirs, this rank's
  std::int64_t crossed_ = 0, wrapped_ = 0;
  Traffic sent_;  // this rank's
};

// The slab backend over `config`; throws std::invalid_argument in a build without MPI.
std::unique_ptr<Backend> make_slab_backend(EngineConfig config);

}  // namespace drumseg::dem
