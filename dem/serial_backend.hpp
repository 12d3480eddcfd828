// The serial reference backend (dem/engine.hpp's Backend): the grains stepped in plain loops on one
// thread, without SIMD intrinsics, to read beside the paper: velocity Verlet (dem/integrator.hpp),
// the contact law of dem/contact_law.hpp on doubles, the walls of dem/walls.hpp. It gives bitwise
// the CPU backend's states (tests/dem/test_backends.cpp): floating-point sums depend on their order,
// so it adds each grain's forces in that backend's order, and reuses that backend's cell grid, pair
// list and block plan, built on one thread, for it (CpuBackend::block_ranges): per grain its
// weight, then the pairs of each block of the list summed on their own in list order and added in
// block order, then the cylinder, then the two caps together. Its force loop, kicks and drifts are
// its own.
#pragma once

#include "dem/cpu_backend.hpp"
#include "dem/plain_forces.hpp"
#include "dem/walls.hpp"

#include <memory>
#include <vector>

namespace drumseg::dem {

class SerialBackend final : public Backend {
public:
  explicit SerialBackend(EngineConfig config);
  std::unique_ptr<Backend> clone() const override { return std::make_unique<SerialBackend>(*this); }
  const char* name() const override { return "serial"; }

  void add(Species s, double x, double y, double z, std::int64_t id) override { lists_.add(s, x, y, z, id); }
  Particles& particles() override { return lists_.particles(); }
  const Particles& particles() const override { return lists_.particles(); }
  const EngineConfig& config() const override { return lists_.config(); }
  void set_omega(double omega) override { lists_.set_omega(omega); }
  double omega() const override { return lists_.omega(); }
  std::int64_t step_count() const override { return lists_.step_count(); }
  void set_step_count(std::int64_t s) override { lists_.set_step_count(s); }

  Advanced advance(std::int64_t steps, double max_overlap) override;
  void compute_forces() override;
  void request_rebuild() override { lists_.request_rebuild(); }
  void rebuild() override { lists_.rebuild(); }

  bool restore(Particles p, std::vector<double> ref_x, std::vector<double> ref_y, std::vector<double> ref_z,
               std::int64_t step) override {
    return lists_.restore(std::move(p), std::move(ref_x), std::move(ref_y), std::move(ref_z), step);
  }
  const std::vector<double>& reference_x() const override { return lists_.reference_x(); }
  const std::vector<double>& reference_y() const override { return lists_.reference_y(); }
  const std::vector<double>& reference_z() const override { return lists_.reference_z(); }
  const ContactHistory& history() const override { return lists_.history(); }
  void set_history(ContactHistory h) override { lists_.set_history(std::move(h)); }

  Energy energy() const override { return lists_.energy(); }
  std::string describe_worst_contact() const override { return lists_.describe_worst_contact(); }
  ContactStats contact_stats() const override { return stats_; }
  std::int64_t rebuild_count() const override { return lists_.rebuild_count(); }
  Elapsed rebuild_time() const override { return lists_.rebuild_time(); }
  std::size_t pair_count() const override { return lists_.pair_count(); }
  int threads() const override { return 1; }

  using Sum = plain::Sum;

private:
  // The forces and torques at the grains' positions, into the particles' fx ... tz. `commit`: the
  // evaluation of step step_count() + 1, which stretches the spring law's springs and keeps them.
  void forces(bool commit);
  // The pairs [begin, end) of the list, each touching pair's force added into block_.
  void pair_forces(std::size_t begin, std::size_t end, const SpringStep* spring);
  // The walls' forces on grain i added into its sums f; the spring law's with its springs against them.
  void wall_forces(const DrumWalls& w, std::size_t i, Sum& f, const SpringStep* spring);
  // The half kick of every grain; the drift, which returns the largest squared displacement from
  // the last list build's positions.
  void kick();
  double drift();

  CpuBackend lists_;  // the grains, the lists and the block plan (single_threaded)
  ContactStats stats_;
  std::vector<Sum> block_;  // one block's sums, per grain
};

}  // namespace drumseg::dem
