// The drum's walls as analytic bodies of infinite mass and radius, each a small type with one
// interface, in the way MercuryDPM separates walls from interactions: `contact(x, y, z, r)` says
// where a grain of radius r at (x, y, z) meets the wall (the overlap, the normal from the grain into
// the wall, the wall surface's velocity there), and `coefficients(large)` the law's coefficients of
// the grain's species against it; the contact law (dem/contact_law.hpp) makes the force
// (wall_force). All branch-free, so that the per-grain loops vectorise: away from a wall the
// overlap is negative and the force an exact zero.
//
// The walls of a drum: the cylinder, turning about +z at omega; two end caps, turning with it or
// at rest (a cap's omega); or, instead of the caps, a periodic axis, which is no body but the
// nearest image of an axial separation (kernel::axial_image) and the wrap of axial positions.
// A new wall shape is a type with these two functions, evaluated where the pass evaluates the others.
#pragma once

#include "dem/contact.hpp"

#include <algorithm>
#include <cmath>

namespace drumseg::dem {

// Where a grain meets a wall. The walls turn about z, so their surfaces move in x and y alone.
struct WallContact {
  double delta;       // overlap: positive where the grain touches
  double nx, ny, nz;  // unit normal from the grain into the wall
  double ux, uy;      // the wall surface's velocity at the contact
};

// One wall's coefficients for each species (a small grain's, then a large one's).
struct WallCoefficients {
  PairCoefficients of[species_count];
  [[gnu::always_inline]] PairCoefficients coefficients(bool large) const {
    return {large ? of[1].k : of[0].k, large ? of[1].gamma : of[0].gamma, large ? of[1].mu : of[0].mu,
            large ? of[1].gamma_t : of[0].gamma_t, large ? of[1].k_t : of[0].k_t};
  }
};

// The cylinder of radius `radius` about z, turning at omega.
struct Cylinder : WallCoefficients {
  double radius, omega;
  [[gnu::always_inline]] WallContact contact(double x, double y, double /*z*/, double r) const {
    // A grain on the axis has no normal, and is far from the cylinder.
    const double rho = std::max(std::sqrt(x * x + y * y), 1e-300);
    const double nx = x / rho, ny = y / rho;
    return {rho - (radius - r), nx, ny, 0.0, -omega * radius * ny, omega * radius * nx};
  }
};

// An end cap, the plane z = at: the low one (Side -1, the grains above it) or the high one (Side +1,
// the grains below it), turning at omega (0: at rest).
template <int Side>
struct Cap : WallCoefficients {
  double at, omega;
  [[gnu::always_inline]] WallContact contact(double x, double y, double z, double r) const {
    const double delta = Side < 0 ? at + r - z : z + r - at;
    return {delta, 0.0, 0.0, static_cast<double>(Side), -omega * y, omega * x};
  }
};

// The periodic axis of length `length`: axial separations are taken to their nearest image, and
// axial positions wrapped into [0, length) at each list build.
struct PeriodicAxis {
  double length;
  double wrap(double z) const { return z - length * std::floor(z / length); }
};

// The walls of a drum of radius `radius` and length `length` turning at omega: the cylinder and the
// two caps, turning with it or at rest. Without caps (a periodic axis) the cap terms are evaluated
// against walls no grain can reach (finite, so that the masked force is an exact zero, not 0 x inf).
struct DrumWalls {
  Cylinder cylinder;
  Cap<-1> low;
  Cap<1> high;
};

inline DrumWalls drum_walls(const ContactTable& table, double radius, double length, bool periodic, bool caps_rotate,
                            double omega) {
  const WallCoefficients cap{{table.cap[small], table.cap[large]}};
  const double cap_omega = caps_rotate ? omega : 0.0;
  return {{{{table.cylinder[small], table.cylinder[large]}}, radius, omega},
          {cap, periodic ? -1e30 : 0.0, cap_omega},
          {cap, periodic ? 1e30 : length, cap_omega}};
}

// A wall's force and torque on a grain.
struct WallForce {
  double fx, fy, fz, tx, ty, tz;
};

// The force of a wall on a grain of radius r with velocity v and spin w, from their contact k and
// the coefficients c: zero where it does not touch (delta <= 0). Always inlined: a call inside the
// per-grain loops stops them vectorising.
// The velocity of the grain's contact point relative to the wall's surface: v + r w x n - u.
[[gnu::always_inline]] inline Vec3 contact_velocity(const WallContact& k, double r, double vx, double vy, double vz,
                                                    double wx, double wy, double wz) {
  return {vx + r * (wy * k.nz - wz * k.ny) - k.ux, vy + r * (wz * k.nx - wx * k.nz) - k.uy,
          vz + r * (wx * k.ny - wy * k.nx)};
}

[[gnu::always_inline]] inline WallForce wall_force(const PairCoefficients& c, const WallContact& k, double r, double vx,
                                                   double vy, double vz, double wx, double wy, double wz) {
  const Vec3 rv = contact_velocity(k, r, vx, vy, vz, wx, wy, wz);
  const ContactForce f = contact_force(c, k.delta, k.nx, k.ny, k.nz, rv.x, rv.y, rv.z);
  const double on = k.delta > 0 ? 1.0 : 0.0;
  return {on * f.fx, on * f.fy, on * f.fz, on * r * f.tx, on * r * f.ty, on * r * f.tz};
}

// The spring law's wall force (spring_contact_force), with the grain's spring against this wall xi,
// stretched over dt: where the grain does not touch, no force, and the spring is begun again (zero).
inline WallForce spring_wall_force(const PairCoefficients& c, const WallContact& k, double r, double vx, double vy,
                                   double vz, double wx, double wy, double wz, double dt, Spring& xi) {
  if (!(k.delta > 0)) {
    xi = {};
    return {0, 0, 0, 0, 0, 0};
  }
  const Vec3 rv = contact_velocity(k, r, vx, vy, vz, wx, wy, wz);
  const ContactForce f = spring_contact_force(c, k.delta, k.nx, k.ny, k.nz, rv.x, rv.y, rv.z, dt, xi);
  return {f.fx, f.fy, f.fz, r * f.tx, r * f.ty, r * f.tz};
}

}  // namespace drumseg::dem
