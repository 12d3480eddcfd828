#include "dem/serial_backend.hpp"

#include "dem/integrator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace drumseg::dem {

namespace {

kernel::Position position(const Particles& p, std::int32_t i) { return {p.x[i], p.y[i], p.z[i], p.radius[i]}; }

kernel::Motion motion(const Particles& p, std::int32_t i) {
  return {p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i], p.species[i] == large ? 1.0 : 0.0, 0};
}

void add_into(SerialBackend::Sum& s, double fx, double fy, double fz, double tx, double ty, double tz) {
  s.fx += fx;
  s.fy += fy;
  s.fz += fz;
  s.tx += tx;
  s.ty += ty;
  s.tz += tz;
}

}  // namespace

SerialBackend::SerialBackend(EngineConfig config) : lists_(std::move(config)) { lists_.single_threaded(); }

void SerialBackend::kick() {
  Particles& p = lists_.particles();
  const double h = 0.5 * lists_.dt();
  for (std::size_t i = 0; i < p.size(); ++i) {
    verlet::half_kick(p.vx[i], p.vy[i], p.vz[i], h, p.inv_mass[i], p.fx[i], p.fy[i], p.fz[i]);
    verlet::half_kick(p.wx[i], p.wy[i], p.wz[i], h, p.inv_inertia[i], p.tx[i], p.ty[i], p.tz[i]);
  }
}

double SerialBackend::drift() {
  Particles& p = lists_.particles();
  const double dt = lists_.dt();
  double max_d2 = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] = verlet::drift(p.x[i], dt, p.vx[i]);
    p.y[i] = verlet::drift(p.y[i], dt, p.vy[i]);
    p.z[i] = verlet::drift(p.z[i], dt, p.vz[i]);
    const double dx = p.x[i] - lists_.reference_x()[i], dy = p.y[i] - lists_.reference_y()[i],
                 dz = p.z[i] - lists_.reference_z()[i];
    max_d2 = std::max(max_d2, dx * dx + dy * dy + dz * dz);
  }
  return max_d2;
}

void SerialBackend::pair_forces(std::size_t begin, std::size_t end, const SpringStep* spring) {
  const Particles& p = lists_.particles();
  const kernel::PairLaw law = lists_.pair_law();
  const bool periodic = lists_.config().periodic;
  for (std::size_t k = begin; k < end; ++k) {
    const std::int32_t i = lists_.pair_i()[k], j = lists_.pair_j()[k];
    const kernel::Position a = position(p, i), b = position(p, j);
    // Touching: the centres closer than the radii's sum, tested on the squares as the lists do.
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double dz = periodic ? kernel::axial_image(b.z - a.z, law.length) : b.z - a.z;
    const double reach = a.r + b.r;
    if (!(dx * dx + dy * dy + dz * dz < reach * reach)) continue;
    const kernel::Motion u = motion(p, i), v = motion(p, j);
    const kernel::PairGeometry g = periodic ? kernel::pair_geometry<true>(a, b, u, v, law.length)
                                            : kernel::pair_geometry<false>(a, b, u, v, law.length);
    const ContactForce f =
        spring ? kernel::spring_pair_force(law, *spring, g, u, v, i, j)
               : contact_force(kernel::pair_coefficients(law, u, v), g.delta, g.nx, g.ny, g.nz, g.rvx, g.rvy, g.rvz);
    // +F and R_i n x F_t on i, -F and R_j n x F_t on j.
    add_into(block_[i], f.fx, f.fy, f.fz, a.r * f.tx, a.r * f.ty, a.r * f.tz);
    Sum& sj = block_[j];
    sj.fx -= f.fx;
    sj.fy -= f.fy;
    sj.fz -= f.fz;
    sj.tx += b.r * f.tx;
    sj.ty += b.r * f.ty;
    sj.tz += b.r * f.tz;
    ++stats_.contacts;
    stats_.max_overlap = std::max(stats_.max_overlap, g.delta / std::min(a.r, b.r));
  }
}

void SerialBackend::wall_forces(const DrumWalls& w, std::size_t i, Sum& f, const SpringStep* spring) {
  const Particles& p = lists_.particles();
  const bool is_large = p.species[i] == large;
  const double x = p.x[i], y = p.y[i], z = p.z[i], r = p.radius[i];
  const double vx = p.vx[i], vy = p.vy[i], vz = p.vz[i], wx = p.wx[i], wy = p.wy[i], wz = p.wz[i];
  const WallContact at[3] = {w.cylinder.contact(x, y, z, r), w.low.contact(x, y, z, r), w.high.contact(x, y, z, r)};
  if (spring) {
    // Each wall with the grain's spring against it, in the order cylinder, low cap, high cap.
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
    return;
  }
  // The paper's law: the cylinder, then the two caps' forces summed, then added.
  const WallForce c = wall_force(w.cylinder.coefficients(is_large), at[0], r, vx, vy, vz, wx, wy, wz);
  add_into(f, c.fx, c.fy, c.fz, c.tx, c.ty, c.tz);
  const WallForce lo = wall_force(w.low.coefficients(is_large), at[1], r, vx, vy, vz, wx, wy, wz);
  const WallForce hi = wall_force(w.high.coefficients(is_large), at[2], r, vx, vy, vz, wx, wy, wz);
  add_into(f, lo.fx + hi.fx, lo.fy + hi.fy, lo.fz + hi.fz, lo.tx + hi.tx, lo.ty + hi.ty, lo.tz + hi.tz);
  stats_.contacts += (at[0].delta > 0) + (at[1].delta > 0) + (at[2].delta > 0);
  const double caps = std::max(at[1].delta, at[2].delta);
  stats_.max_overlap = std::max({stats_.max_overlap, at[0].delta / r, (caps > 0 ? caps : 0.0) / r});
}

void SerialBackend::forces(bool commit) {
  Particles& p = lists_.particles();
  const EngineConfig& cfg = lists_.config();
  const std::size_t n = p.size();
  stats_ = {};
  SpringStep spring{&lists_.springs(), p.id.data(), lists_.step_count() + (commit ? 1 : 0), commit ? lists_.dt() : 0.0,
                    commit};
  const SpringStep* law_state = cfg.table.spring ? &spring : nullptr;
  // Gravity: a grain's weight from 1 / (1 / m), the grains' inverse masses, as the CPU backend has it.
  std::vector<Sum> f(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double m = 1.0 / (1.0 / cfg.species.mass[p.species[i]]);
    f[i] = {m * cfg.gravity.x, m * cfg.gravity.y, m * cfg.gravity.z, 0, 0, 0};
  }
  // The pairs, block by block: each block's sums start from zero and are added in block order.
  block_.resize(n);
  for (const CpuBackend::PairRange& blk : lists_.block_ranges()) {
    std::fill(block_.begin(), block_.end(), Sum{});
    pair_forces(blk.begin, blk.end, law_state);
    for (std::size_t i = 0; i < n; ++i)
      add_into(f[i], block_[i].fx, block_[i].fy, block_[i].fz, block_[i].tx, block_[i].ty, block_[i].tz);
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
