// The plain loops' pieces that the serial reference backend (dem/serial_backend.hpp) and the slab
// backend (dem/slab_backend.hpp) share: a grain's weight, one pair's force, the walls' forces on a
// grain under the paper's law, in the arithmetic and order of the CPU backend's kernels, so that
// sums made of them in that backend's order are bitwise its own.
#pragma once

#include "dem/contact_history.hpp"
#include "dem/engine.hpp"
#include "dem/integrator.hpp"
#include "dem/pair_kernel.hpp"
#include "dem/walls.hpp"

#include <algorithm>
#include <cstdint>

namespace drumseg::dem::plain {

// A grain's sums of forces and torques.
struct Sum {
  double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
};

inline void add_into(Sum& s, double fx, double fy, double fz, double tx, double ty, double tz) {
  s.fx += fx;
  s.fy += fy;
  s.fz += fz;
  s.tx += tx;
  s.ty += ty;
  s.tz += tz;
}
inline void add_into(Sum& s, const Sum& a) { add_into(s, a.fx, a.fy, a.fz, a.tx, a.ty, a.tz); }

// Gravity: a grain's weight from 1 / (1 / m), the grains' inverse masses, as the CPU backend has it.
inline Sum weight(const EngineConfig& cfg, unsigned char species) {
  const double m = 1.0 / (1.0 / cfg.species.mass[species]);
  return {m * cfg.gravity.x, m * cfg.gravity.y, m * cfg.gravity.z, 0, 0, 0};
}

inline kernel::Position position(const Particles& p, std::int32_t i) { return {p.x[i], p.y[i], p.z[i], p.radius[i]}; }

inline kernel::Motion motion(const Particles& p, std::int32_t i) {
  return {p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i], p.species[i] == large ? 1.0 : 0.0, 0};
}

// A touching pair's force on its two grains: +F and R_i n x F_t on i, -F and R_j n x F_t on j.
struct PairForce {
  double fx, fy, fz;     // on i; -F on j
  double tix, tiy, tiz;  // the torque on i
  double tjx, tjy, tjz;  // on j
  double overlap;        // of the smaller radius
};

// Pair (i, j) of the list: false where it does not touch (the centres closer than the radii's sum,
// tested on the squares as the lists do), else its force. `spring`: the spring law's state, or nullptr.
inline bool pair_force(const Particles& p, const kernel::PairLaw& law, bool periodic, std::int32_t i, std::int32_t j,
                       const SpringStep* spring, PairForce& out) {
  const kernel::Position a = position(p, i), b = position(p, j);
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double dz = periodic ? kernel::axial_image(b.z - a.z, law.length) : b.z - a.z;
  const double reach = a.r + b.r;
  if (!(dx * dx + dy * dy + dz * dz < reach * reach)) return false;
  const kernel::Motion u = motion(p, i), v = motion(p, j);
  const kernel::PairGeometry g = periodic ? kernel::pair_geometry<true>(a, b, u, v, law.length)
                                          : kernel::pair_geometry<false>(a, b, u, v, law.length);
  const ContactForce f =
      spring ? kernel::spring_pair_force(law, *spring, g, u, v, i, j)
             : contact_force(kernel::pair_coefficients(law, u, v), g.delta, g.nx, g.ny, g.nz, g.rvx, g.rvy, g.rvz);
  out = {f.fx,       f.fy,       f.fz,       a.r * f.tx, a.r * f.ty, a.r * f.tz,
         b.r * f.tx, b.r * f.ty, b.r * f.tz, g.delta / std::min(a.r, b.r)};
  return true;
}

inline void add_on_i(Sum& s, const PairForce& f) { add_into(s, f.fx, f.fy, f.fz, f.tix, f.tiy, f.tiz); }
inline void add_on_j(Sum& s, const PairForce& f) {
  s.fx -= f.fx;
  s.fy -= f.fy;
  s.fz -= f.fz;
  s.tx += f.tjx;
  s.ty += f.tjy;
  s.tz += f.tjz;
}

// Grain i's contacts with the three walls (cylinder, low cap, high cap).
inline void wall_contacts(const DrumWalls& w, const Particles& p, std::size_t i, WallContact (&at)[3]) {
  const double x = p.x[i], y = p.y[i], z = p.z[i], r = p.radius[i];
  at[0] = w.cylinder.contact(x, y, z, r);
  at[1] = w.low.contact(x, y, z, r);
  at[2] = w.high.contact(x, y, z, r);
}

// The paper's law: the cylinder's force on grain i added into f, then the two caps' forces summed,
// then added; the contacts and the largest overlap into `stats`.
inline void paper_walls(const DrumWalls& w, const Particles& p, std::size_t i, Sum& f, ContactStats& stats) {
  const bool is_large = p.species[i] == large;
  const double r = p.radius[i];
  const double vx = p.vx[i], vy = p.vy[i], vz = p.vz[i], wx = p.wx[i], wy = p.wy[i], wz = p.wz[i];
  WallContact at[3];
  wall_contacts(w, p, i, at);
  const WallForce c = wall_force(w.cylinder.coefficients(is_large), at[0], r, vx, vy, vz, wx, wy, wz);
  add_into(f, c.fx, c.fy, c.fz, c.tx, c.ty, c.tz);
  const WallForce lo = wall_force(w.low.coefficients(is_large), at[1], r, vx, vy, vz, wx, wy, wz);
  const WallForce hi = wall_force(w.high.coefficients(is_large), at[2], r, vx, vy, vz, wx, wy, wz);
  add_into(f, lo.fx + hi.fx, lo.fy + hi.fy, lo.fz + hi.fz, lo.tx + hi.tx, lo.ty + hi.ty, lo.tz + hi.tz);
  stats.contacts += (at[0].delta > 0) + (at[1].delta > 0) + (at[2].delta > 0);
  const double caps = std::max(at[1].delta, at[2].delta);
  stats.max_overlap = std::max({stats.max_overlap, at[0].delta / r, (caps > 0 ? caps : 0.0) / r});
}

// The half kick of grains [begin, end) by their forces and torques (h = dt / 2).
inline void kick(Particles& p, double h, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    verlet::half_kick(p.vx[i], p.vy[i], p.vz[i], h, p.inv_mass[i], p.fx[i], p.fy[i], p.fz[i]);
    verlet::half_kick(p.wx[i], p.wy[i], p.wz[i], h, p.inv_inertia[i], p.tx[i], p.ty[i], p.tz[i]);
  }
}

// The drift of grains [begin, end); returns their largest squared displacement from the list
// build's positions rx, ry, rz (indexed alike).
inline double drift(Particles& p, double dt, const double* rx, const double* ry, const double* rz, std::size_t begin,
                    std::size_t end) {
  double max_d2 = 0;
  for (std::size_t i = begin; i < end; ++i) {
    p.x[i] = verlet::drift(p.x[i], dt, p.vx[i]);
    p.y[i] = verlet::drift(p.y[i], dt, p.vy[i]);
    p.z[i] = verlet::drift(p.z[i], dt, p.vz[i]);
    const double dx = p.x[i] - rx[i], dy = p.y[i] - ry[i], dz = p.z[i] - rz[i];
    max_d2 = std::max(max_d2, dx * dx + dy * dy + dz * dz);
  }
  return max_d2;
}

}  // namespace drumseg::dem::plain
