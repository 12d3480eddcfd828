// The pair loop's kernels over packed grain records, in two implementations that give bitwise the
// same results: portable C++, and AVX2 and AVX-512 with explicit transposes.
//
// Why packed records: a pair's force needs ten values of each of its two grains. Kept in ten arrays
// (the engine's structure of arrays), a vector of eight pairs takes 160 scalar loads and as many
// inserts to assemble, since AMD's cores run AVX-512 gathers slower than that (CMakeLists.txt).
// In records (position and radius in 32 bytes, velocity and spin and species in 64) the same
// values are 24 vector loads and a few dozen shuffles,
// and a pair's six sums go into one 64-byte slot of the block buffer in one load and one store.
//
// The force kernels only load the pairs' records, transpose them into lanes, pick the coefficients
// by the pair's kind and scatter the sums: the contact law itself is the one evaluator of
// dem/contact_law.hpp, instantiated on doubles and on four and eight lanes, so (compiled without
// contraction into fused multiply-adds) the implementations agree to the bit
// (tests/dem/test_kernels.cpp).
#pragma once

#include "dem/contact.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace drumseg::dem {
struct SpringStep;
}

namespace drumseg::dem::kernel {

struct alignas(32) Position {
  double x, y, z, r;
};
// A grain's motion and its species (0 small, 1 large, as a double so that it loads with the spin):
// the pair law and the walls take a grain's coefficients from it, never from its radius.
struct alignas(64) Motion {
  double vx, vy, vz, wx, wy, wz, species, pad;
};
// A grain's share of a block's force sums (the pads stay zero).
struct alignas(64) Slot {
  double fx, fy, fz, tx, ty, tz, pad0, pad1;
};

// The pair law's coefficients by the number of large grains in the pair (0, 1, 2), told by the
// grains' species (Motion::species).
struct PairLaw {
  double k[3], gamma[3], mu[3], gamma_t[3];
  double k_t[3];  // the spring law's tangential stiffness (unread by the other laws' kernels)
  double length = 0;  // of the periodic axis
};

enum class Isa { portable, avx2, avx512 };
#if defined(__AVX512F__)
inline constexpr Isa native = Isa::avx512;
#elif defined(__AVX2__)
inline constexpr Isa native = Isa::avx2;
#else
inline constexpr Isa native = Isa::portable;
#endif

// The nearest periodic image of an axial separation. Positions are wrapped into [0, l) at every
// list build and move less than a skin before the next, so |dz| < 1.5 l: a compare each way
// does what a division and a rounding did (at |dz| = l/2 both keep dz, as nearbyint's ties do),
// at a fraction of the cost in the scalar filters.
inline double axial_image(double dz, double l) {
  const double half = 0.5 * l;
  return dz - l * ((dz > half ? 1.0 : 0.0) - (dz < -half ? 1.0 : 0.0));
}

// The grains' structure of arrays, as the kernels read and write it.
// s: the species as Motion holds it.
struct GrainColumns {
  const double *x, *y, *z, *r, *vx, *vy, *vz, *wx, *wy, *wz, *s;
};
// The same fields as writable columns: a piece of grains unpacked from the records.
struct FieldColumns {
  double *x, *y, *z, *r, *vx, *vy, *vz, *wx, *wy, *wz, *s;
  FieldColumns from(std::ptrdiff_t k) const {
    return {x + k, y + k, z + k, r + k, vx + k, vy + k, vz + k, wx + k, wy + k, wz + k, s + k};
  }
  operator GrainColumns() const { return {x, y, z, r, vx, vy, vz, wx, wy, wz, s}; }
};
struct SumColumns {
  double *fx, *fy, *fz, *tx, *ty, *tz;
  SumColumns from(std::ptrdiff_t k) const { return {fx + k, fy + k, fz + k, tx + k, ty + k, tz + k}; }
};

// Grains [i0, i1) from the columns into the records.
template <Isa isa>
void pack(const GrainColumns& c, Position* pos, Motion* mot, std::int64_t i0, std::int64_t i1);

// Records [0, count) into the columns [0, count): pack's inverse.
template <Isa isa>
void unpack(const Position* pos, const Motion* mot, const FieldColumns& c, std::int64_t count);

// The pairs pi/pj[0, count) closer than `gap` to touching, in order, into out_i/out_j (which hold
// `count`); returns their number.
template <Isa isa, bool Periodic>
std::size_t close_pairs(const std::int32_t* pi, const std::int32_t* pj, std::size_t count, double gap,
                        const Position* pos, double length, std::int32_t* out_i, std::int32_t* out_j);

// The forces of the touching pairs ti/tj[0, n), added in list order into the slots (grain i at
// slot (i + oi) & mask, j at (j + oj) & mask: a mask of all ones for a buffer as long as its window,
// a power of two less one for a ring); returns the largest overlap, of the smaller radius.
template <Isa isa, bool Periodic>
double pair_forces(const PairLaw& law, const Position* pos, const Motion* mot, const std::int32_t* ti,
                   const std::int32_t* tj, std::size_t n, Slot* slots, std::ptrdiff_t oi, std::ptrdiff_t oj,
                   std::ptrdiff_t mask);

// A pair's geometry: the overlap, the unit normal from i to j and the velocity of i's contact point
// relative to j's, v_i - v_j + (R_i w_i + R_j w_j) x n.
struct PairGeometry {
  double delta, nx, ny, nz, rvx, rvy, rvz;
};

template <bool Periodic>
[[gnu::always_inline]] inline PairGeometry pair_geometry(const Position& a, const Position& b, const Motion& u,
                                                         const Motion& v, double l) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  double dz = b.z - a.z;
  if constexpr (Periodic) dz = axial_image(dz, l);
  const double ri = a.r, rj = b.r;
  const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
  const double inv_r = 1.0 / r;
  const double nx = dx * inv_r, ny = dy * inv_r, nz = dz * inv_r;
  const double ax = ri * u.wx + rj * v.wx, ay = ri * u.wy + rj * v.wy, az = ri * u.wz + rj * v.wz;
  return {ri + rj - r, nx, ny, nz, u.vx - v.vx + (ay * nz - az * ny), u.vy - v.vy + (az * nx - ax * nz),
          u.vz - v.vz + (ax * ny - ay * nx)};
}

[[gnu::always_inline]] inline PairCoefficients pair_coefficients(const PairLaw& law, const Motion& u, const Motion& v) {
  const int kind = (u.species > 0) + (v.species > 0);
  return {law.k[kind], law.gamma[kind], law.mu[kind], law.gamma_t[kind], law.k_t[kind]};
}

// The spring law's force on i of pair (i, j), of geometry g and motions u and v, from and into its
// contact's spring (dem/contact_history.hpp): pair_forces_spring's, pair by pair.
ContactForce spring_pair_force(const PairLaw& law, const SpringStep& spring, const PairGeometry& g, const Motion& u,
                               const Motion& v, std::int32_t i, std::int32_t j);

// pair_forces under the spring law (Tangential::spring): pair by pair in list order, each reading and
// updating its contact's spring (dem/contact_history.hpp), scalar on any machine.
template <bool Periodic>
double pair_forces_spring(const PairLaw& law, const SpringStep& spring, const Position* pos, const Motion* mot,
                          const std::int32_t* ti, const std::int32_t* tj, std::size_t n, Slot* slots, std::ptrdiff_t oi,
                          std::ptrdiff_t oj, std::ptrdiff_t mask);

// A list build's gathered neighbourhood of one cell: the candidates' positions, reaches (radius)
// and indices, and a byte per candidate for the portable kernel's flags.
struct Candidates {
  const double *x, *y, *z, *r;
  const std::int32_t* j;
  unsigned char* within;
};

// The candidates [k0, k1) within reach of grain i at (x, y, z) (reach: its radius and the skin,
// plus the candidate's radius), appended in order as pairs (i, j) to out_i/out_j from n (which
// have room for all of them and 3 more); returns the new count.
template <Isa isa, bool Periodic>
std::size_t append_within(std::int32_t i, double x, double y, double z, double reach, const Candidates& c,
                          std::size_t k0, std::size_t k1, double length, std::int32_t* out_i, std::int32_t* out_j,
                          std::size_t n);

// Adds slots [0, count) into the sums [0, count), and with `clear` leaves them zero.
template <Isa isa>
void drain(const SumColumns& f, Slot* slots, std::int64_t count, bool clear);

}  // namespace drumseg::dem::kernel
