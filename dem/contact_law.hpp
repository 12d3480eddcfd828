// The paper's contact law, written once over a lane type L: `double` for the scalar paths (the
// portable pair kernel, the walls), a vector of four or eight doubles for the AVX2 and AVX-512 pair
// kernels (dem/pair_kernel.cpp). The kernels only load the pairs' records, transpose them into
// lanes, pick the coefficients by the pair's kind and scatter the result; every rounding of the law
// is here, in one order, so all of them agree to the bit (tests/dem/test_kernels.cpp).
//
//   F_n = k delta + gamma d(delta)/dt,  delta = R_i + R_j - r_ij > 0,
//   F_t = -min(mu max(F_n, 0), gamma_t |v_s|) v_s / |v_s|.
//
// A lane type provides +, -, *, / and unary -, and these free functions (found by ADL for the
// vector types; for double they are below):
//   sqrt(a), positive_part(a) = max(a, 0) with NaN to 0, select_le(a, b, x, y) = a <= b ? x : y.
// The law runs in two stages so that a vector kernel can put its passes between them: the normal
// force and the sliding velocity (up to its square root), then the tangential force and the torque
// arm. A new law is a second evaluator of the same shape (see docs/ARCHITECTURE.md).
#pragma once

#include <cmath>

namespace drumseg::dem {

inline double positive_part(double a) { return a > 0 ? a : 0.0; }
inline double select_le(double a, double b, double x, double y) { return a <= b ? x : y; }

template <class L>
struct LawCoefficients {
  L k, gamma, mu, gamma_t;  // N/m, kg/s, -, kg/s (gamma_t as applied, after the tangential treatment)
};

// Stage one's result, all that stage two needs: the normal force, the sliding (tangential)
// velocity of the contact point and the friction's two bounds' coefficients.
template <class L>
struct Sliding {
  L vtx, vty, vtz, vt;  // v_s and |v_s|
  L fn;                 // normal force, positive repulsive
  L coulomb;            // mu max(F_n, 0): a contact pulling apart carries no friction
  L gamma_t;
};

// The force on grain i and n x F_t, whose product with a radius is that grain's torque.
template <class L>
struct LawForce {
  L fx, fy, fz, tx, ty, tz;
};

// n: unit normal from i towards the other body; v: velocity of i's contact point relative to the
// other body's. The paper prints "- gamma d(delta)/dt"; with delta growing on approach that sign
// feeds energy in, so the dashpot here opposes the approach, as every spring-dashpot does.
template <class L>
inline Sliding<L> normal_and_sliding(const LawCoefficients<L>& c, L delta, L nx, L ny, L nz, L vx, L vy, L vz) {
  using std::sqrt;
  const L vn = vx * nx + vy * ny + vz * nz;  // d(delta)/dt
  const L fn = c.k * delta + c.gamma * vn;
  const L vtx = vx - vn * nx, vty = vy - vn * ny, vtz = vz - vn * nz;
  const L vt = sqrt(vtx * vtx + vty * vty + vtz * vtz);
  return {vtx, vty, vtz, vt, fn, c.mu * positive_part(fn), c.gamma_t};
}

template <class L>
inline LawForce<L> tangential_and_total(const Sliding<L>& s, L nx, L ny, L nz) {
  // The scale of v_s: -min(coulomb, gamma_t |v_s|) / |v_s|, which is -gamma_t as v_s -> 0.
  const L viscous = s.gamma_t * s.vt;
  const L scale = select_le(viscous, s.coulomb, -s.gamma_t, -s.coulomb / s.vt);
  const L ftx = scale * s.vtx, fty = scale * s.vty, ftz = scale * s.vtz;
  const L nfn = -s.fn;
  return {nfn * nx + ftx, nfn * ny + fty, nfn * nz + ftz, ny * ftz - nz * fty, nz * ftx - nx * ftz, nx * fty - ny * ftx};
}

}  // namespace drumseg::dem
