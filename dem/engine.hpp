// The particle engine: spheres in a rotating drum (analytic cylinder of radius R about z, end caps
// at z = 0 and z = l or a periodic axis), velocity Verlet, the contact law of dem/contact_law.hpp.
//
// `Engine` is a facade over a backend (`Backend`, below), which holds the grains and steps them:
// the CPU backend (dem/cpu_backend.hpp: the cell grid, the pair list in blocks, the threads' sweep,
// SIMD kernels) or the serial reference backend (dem/serial_backend.hpp: plain loops, one thread),
// which give bitwise the same states. A GPU or a distributed backend is a third implementation of
// the interface (docs/ARCHITECTURE.md, "The backend seam"). Observers, runs, fills and tests use
// the facade; every call crosses the seam once, none per grain or pair.
#pragma once

#include "dem/contact.hpp"
#include "dem/contact_history.hpp"

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace drumseg::dem {

struct Particles {
  std::vector<double> x, y, z, vx, vy, vz, wx, wy, wz;  // m, m/s, rad/s
  std::vector<double> fx, fy, fz, tx, ty, tz;           // N, N m (at the current positions)
  // A grain's species' values (Engine::add). Inside advance() the CPU backend takes the inverse mass
  // and inertia from the species, as the pair law and the walls take their coefficients; the arrays
  // are for observers.
  std::vector<double> radius, inv_mass, inv_inertia;
  std::vector<unsigned char> species;
  std::vector<std::int64_t> id;     // stable identity across re-sorting
  std::vector<std::int32_t> label;  // tracking label (see OutputSpec)

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
};

struct EngineConfig {
  double drum_radius = 0, drum_length = 0;
  bool periodic = false;
  bool caps_rotate = true;
  Vec3 gravity{0, -9.81, 0};
  double skin = 2e-3;
  // Which backend steps the grains (Engine): the CPU engine, the serial reference, which gives
  // bitwise the same states in plain loops on one thread, or the slab backend, which gives them on
  // the MPI ranks of the run (dem/slab_backend.hpp).
  enum class BackendKind { cpu, serial, slab } backend = BackendKind::cpu;
  // Slots of a ring buffer (a power of two, at least 64; 0 for none): a block of the pair list whose
  // grains no other block's sweep waits for adds into a ring of this many slots, reused as it sweeps,
  // instead of a buffer as long as its window (the sums are the same).
  std::int32_t ring_slots = 4096;
  // The grains' sort order (see CpuBackend: the cell grid); automatic picks the transverse order for
  // drums shorter than their diameter (periodic) or half of it (caps).
  enum class GridOrder { automatic, axial, transverse } order = GridOrder::automatic;
  // A step measures the grains' displacements from the list build's positions only where a bound on
  // them (the sum of the steps' fastest moves), grown by this many of the last step's moves, might
  // reach the rebuild's; a step that outruns it is measured in a pass of its own. 0: that pass runs
  // once a list, at the step that crosses.
  double measure_ahead = 2.0;
  ContactTable table;
  SpeciesProperties species;
};

struct Energy {
  double translational = 0, rotational = 0, potential = 0, elastic = 0;
  double total() const { return translational + rotational + potential + elastic; }
};

struct ContactStats {
  std::int64_t contacts = 0;    // touching pairs, grain-grain and grain-wall
  double max_overlap = 0;       // largest delta / R_i over all contacts
};

// What advance() did: the steps taken and the largest of their largest overlaps (of a radius).
struct Advanced {
  std::int64_t steps = 0;
  double max_overlap = 0;
};

// Time spent in rebuilds, summed: wall-clock and CPU time of the process (all threads).
struct Elapsed {
  double wall = 0, cpu = 0;  // s
};

// What a backend does; Engine below documents each call. The state a backend exchanges with the
// rest of the program is the grains (particles(): the host's copy, current between calls), the
// reference positions of the last list build and the spring law's history (a checkpoint's), the
// rotation rate and the step count; everything else (lists, buffers, device memory, halos) is its
// own.
class Backend {
public:
  virtual ~Backend() = default;
  virtual std::unique_ptr<Backend> clone() const = 0;
  virtual const char* name() const = 0;

  virtual void add(Species s, double x, double y, double z, std::int64_t id) = 0;
  virtual Particles& particles() = 0;
  virtual const Particles& particles() const = 0;
  virtual const EngineConfig& config() const = 0;
  virtual void set_omega(double omega) = 0;
  virtual double omega() const = 0;
  virtual std::int64_t step_count() const = 0;
  virtual void set_step_count(std::int64_t s) = 0;

  virtual Advanced advance(std::int64_t steps, double max_overlap) = 0;
  virtual void compute_forces() = 0;
  virtual void request_rebuild() = 0;
  virtual void rebuild() = 0;

  virtual bool restore(Particles p, std::vector<double> ref_x, std::vector<double> ref_y, std::vector<double> ref_z,
                       std::int64_t step) = 0;
  virtual const std::vector<double>& reference_x() const = 0;
  virtual const std::vector<double>& reference_y() const = 0;
  virtual const std::vector<double>& reference_z() const = 0;
  virtual const ContactHistory& history() const = 0;
  virtual void set_history(ContactHistory h) = 0;

  virtual Energy energy() const = 0;
  virtual std::string describe_worst_contact() const = 0;
  virtual ContactStats contact_stats() const = 0;
  virtual std::int64_t rebuild_count() const = 0;
  virtual Elapsed rebuild_time() const = 0;
  virtual std::size_t pair_count() const = 0;
  virtual int threads() const = 0;
};

// The backend `config.backend` names, over `config`.
std::unique_ptr<Backend> make_backend(EngineConfig config);

class Engine {
public:
  using Advanced = dem::Advanced;
  using Elapsed = dem::Elapsed;

  explicit Engine(EngineConfig config) : b_(make_backend(std::move(config))) {}
  Engine(const Engine& o) : b_(o.b_->clone()) {}
  Engine& operator=(const Engine& o) {
    if (this != &o) b_ = o.b_->clone();
    return *this;
  }
  Engine(Engine&&) = default;
  Engine& operator=(Engine&&) = default;

  // The backend, for what is particular to one (the CPU schedule's tests and benchmarks).
  const Backend& backend() const { return *b_; }

  // Adds a grain at rest; call rebuild() (or step()) afterwards.
  void add(Species s, double x, double y, double z, std::int64_t id) { b_->add(s, x, y, z, id); }
  // The grains, current between calls: an observer reads them, a caller that changes them calls
  // compute_forces() (or request_rebuild()) before the next step.
  Particles& particles() { return b_->particles(); }
  const Particles& particles() const { return b_->particles(); }
  const EngineConfig& config() const { return b_->config(); }

  void set_omega(double omega) { b_->set_omega(omega); }  // rad/s about +z
  double omega() const { return b_->omega(); }
  double dt() const { return config().table.dt; }
  std::int64_t step_count() const { return b_->step_count(); }
  void set_step_count(std::int64_t s) { b_->set_step_count(s); }

  // One velocity-Verlet step: half kick, drift, list upkeep, forces, half kick.
  void step() { advance(1); }
  // `steps` steps, or fewer: it stops after the step that follows the first one whose largest
  // overlap (contact_stats) is above `max_overlap` (that step has begun by then). The state is
  // bitwise that of as many step() calls.
  Advanced advance(std::int64_t steps, double max_overlap = std::numeric_limits<double>::infinity()) {
    return b_->advance(steps, max_overlap);
  }
  // Forces at the current state, e.g. after adding grains or loading a checkpoint.
  void compute_forces() { b_->compute_forces(); }
  // The next step rebuilds the list even if no grain moved far (checkpoints rely on it).
  void request_rebuild() { b_->request_rebuild(); }
  // Sorts by cell and builds the list now; forces are not touched.
  void rebuild() { b_->rebuild(); }
  // A checkpointed state: particles in the order of their last list build and the positions
  // of that build. The list is rebuilt from those positions, exactly as it was, so the run
  // continues bitwise as if never stopped. Forces are taken as stored. Returns false where the
  // particles are not in this engine's order of those positions (a checkpoint of an engine that
  // sorted otherwise): they are then sorted and the list built from where they are now, and the
  // run goes on, no longer bitwise as if never stopped.
  bool restore(Particles p, std::vector<double> ref_x, std::vector<double> ref_y, std::vector<double> ref_z,
               std::int64_t step) {
    return b_->restore(std::move(p), std::move(ref_x), std::move(ref_y), std::move(ref_z), step);
  }
  const std::vector<double>& reference_x() const { return b_->reference_x(); }
  const std::vector<double>& reference_y() const { return b_->reference_y(); }
  const std::vector<double>& reference_z() const { return b_->reference_z(); }
  // The spring law's per-contact state (empty under the other laws), in the grains' order. A
  // checkpoint's is set before restore(), in the order of the checkpoint's grains.
  const ContactHistory& history() const { return b_->history(); }
  void set_history(ContactHistory h) { b_->set_history(std::move(h)); }

  Energy energy() const { return b_->energy(); }
  // The contact with the largest overlap, in words (a cold path, for error messages).
  std::string describe_worst_contact() const { return b_->describe_worst_contact(); }
  ContactStats contact_stats() const { return b_->contact_stats(); }
  std::int64_t rebuild_count() const { return b_->rebuild_count(); }
  Elapsed rebuild_time() const { return b_->rebuild_time(); }
  std::size_t pair_count() const { return b_->pair_count(); }
  // The threads the backend's passes may run on.
  int threads() const { return b_->threads(); }

private:
  std::unique_ptr<Backend> b_;
};

}  // namespace drumseg::dem
