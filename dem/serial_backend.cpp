#include "dem/serial_backend.hpp"

#include "dem/integrator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace drumseg::dem {

using plain::add_into;

SerialBackend::SerialBackend(EngineConfig config) : lists_(std::move(config)) { lists_.single_threaded(); }

void SerialBackend::kick() {
  Particles& p = lists_.particles();
  plain::kick(p, 0.5 * lists_.dt(), 0, p.size());
}

double SerialBackend::drift() {
  Particles& p = lists_.particles();
  return plain::drift(p, lists_.dt(), lists_.reference_x().data(), lists_.reference_y().data(),
                      lists_.reference_z().data(), 0, p.size());
}

void SerialBackend::pair_forces(std::size_t begin, std::size_t end, const SpringStep* spring) {
  const Particles& p = lists_.particles();
  const kernel::PairLaw law = lists_.pair_law();
  const bool periodic = lists_.config().periodic;
  for (std::size_t k = begin; k < end; ++k) {
    const std::int32_t i = lists_.pair_i()[k], j = lists_.pair_j()[k];
    plain::PairForce f;
    if (!plain::pair_force(p, law, periodic, i, j, spring, f)) continue;
    plain::add_on_i(block_[i], f);
    plain::add_on_j(block_[j], f);
    ++stats_.contacts;
    stats_.max_overlap = std::max(stats_.max_overlap, f.overlap);
  }
}

void SerialBackend::wall_forces(const DrumWalls& w, std::size_t i, Sum& f, const SpringStep* spring) {
  if (!spring) {
    plain::paper_walls(w, lists_.particles(), i, f, stats_);
    return;
  }
  // Each wall with the grain's spring against it, in the order cylinder, low cap, high cap.
  const Particles& p = lists_.particles();
  const bool is_large = p.species[i] == large;
  const double r = p.radius[i];
  const double vx = p.vx[i], vy = p.vy[i], vz = p.vz[i], wx = p.wx[i], wy = p.wy[i], wz = p.wz[i];
  WallContact at[3];
  plain::wall_contacts(w, p, i, at);
  ContactHistory::WallSprings& held = lists_.springs().walls(i);
  Spring* xi[3] = {&held.cylinder, &held.low, &held.high};
  const PairCoefficients c[3] = {w.cylinder.coefficients(is_large), w.low.coefficients(is_large),
                                 w.high.coefficients(is_large)};
  for (int k = 0; k < 3; ++k) {
    Spring s = *xi[k];
    const WallForce wf = spring_wall_force(c[k], at[k], r, vx, vy, vz, wx, wy, wz, spring->dt, s);
    if (spring->commit) *xi[k] = s;
    add_into(f, wf.fx, wf.fy, wf.fz, wf.tx, wf.ty, wf.tz);
    stats_.contacts += at[k].delta > 0;
    stats_.max_overlap = std::max(stats_.max_overlap, at[k].delta / r);
  }
}

void SerialBackend::forces(bool commit) {
  Particles& p = lists_.particles();
  const EngineConfig& cfg = lists_.config();
  const std::size_t n = p.size();
  stats_ = {};
  SpringStep spring{&lists_.springs(), p.id.data(), lists_.step_count() + (commit ? 1 : 0), commit ? lists_.dt() : 0.0,
                    commit};
  const SpringStep* law_state = cfg.table.spring ? &spring : nullptr;
  std::vector<Sum> f(n);
  for (std::size_t i = 0; i < n; ++i) f[i] = plain::weight(cfg, p.species[i]);
  // The pairs, block by block: each block's sums start from zero and are added in block order.
  block_.resize(n);
  for (const CpuBackend::PairRange& blk : lists_.block_ranges()) {
    std::fill(block_.begin(), block_.end(), Sum{});
    pair_forces(blk.begin, blk.end, law_state);
    for (std::size_t i = 0; i < n; ++i) add_into(f[i], block_[i]);
  }
  const DrumWalls walls = drum_walls(cfg.table, cfg.drum_radius, cfg.drum_length, cfg.periodic, cfg.caps_rotate,
                                     lists_.omega());
  for (std::size_t i = 0; i < n; ++i) {
    wall_forces(walls, i, f[i], law_state);
    p.fx[i] = f[i].fx;
    p.fy[i] = f[i].fy;
    p.fz[i] = f[i].fz;
    p.tx[i] = f[i].tx;
    p.ty[i] = f[i].ty;
    p.tz[i] = f[i].tz;
  }
  if (law_state && lists_.springs().overflowed())
    throw std::runtime_error("contact history: a grain touches more than " + std::to_string(ContactHistory::capacity) +
                             " grains of greater id at once (dem/contact_history.hpp's capacity)");
}

void SerialBackend::compute_forces() {
  if (lists_.rebuild_requested()) lists_.rebuild();
  forces(false);
}

Advanced SerialBackend::advance(std::int64_t steps, double max_overlap) {
  Advanced out;
  if (steps <= 0) return out;
  if (lists_.reference_x().size() != lists_.particles().size()) lists_.rebuild();
  const double half_skin = 0.5 * lists_.config().skin;
  for (std::int64_t s = 0; s < steps; ++s) {
    kick();
    // A pair can close by the sum of both grains' displacements: rebuild at half the skin.
    if (drift() > half_skin * half_skin || lists_.rebuild_requested()) lists_.rebuild();
    forces(true);
    kick();
    lists_.set_step_count(lists_.step_count() + 1);
    ++out.steps;
    // A NaN (compares false) is kept: it is above any limit.
    if (!std::isnan(out.max_overlap) && !(stats_.max_overlap <= out.max_overlap)) out.max_overlap = stats_.max_overlap;
    // Over the limit: one step more, then the run ends.
    if (s + 1 < steps && !(stats_.max_overlap <= max_overlap)) steps = s + 2;
  }
  return out;
}

}  // namespace drumseg::dem
