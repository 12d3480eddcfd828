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

// The second law: a tangential spring with a Coulomb cap (Cundall and Strack 1979), the history
// carried per contact, in the form of Luding, Granular Matter 10, 235 (2008), eqs. 17-18, which LAMMPS's
// pair granular `tangential linear_history` also evaluates. The normal force and v_s are stage one's
// above; its gamma_t is the tangential dashpot gamma_t^s of this law. The stored spring xi (the
// tangential displacement of i's contact point from the other body's since the contact began) is, at
// each step, turned into the current tangent plane keeping its length, then stretched by v_s dt:
//   xi <- |xi| P(xi) / |P(xi)| + v_s dt,   P(xi) = xi - (xi . n) n,
//   F_t* = -k_t xi - gamma_t^s v_s,
// and where |F_t*| exceeds mu max(F_n, 0) the force is capped and the spring shortened to match:
//   F_t = mu max(F_n, 0) F_t* / |F_t*|,   xi = -(F_t + gamma_t^s v_s) / k_t.
// Scalar only: it reads and writes a contact's own state, so the pair loop runs it pair by pair.
struct Spring {
  double x = 0, y = 0, z = 0;
};

// The force on i and n x F_t, as tangential_and_total; `xi` is the contact's spring, updated.
inline LawForce<double> spring_tangential_and_total(const Sliding<double>& s, double nx, double ny, double nz,
                                                     double k_t, double dt, Spring& xi) {
  using std::sqrt;
  const double along = xi.x * nx + xi.y * ny + xi.z * nz;
  const double px = xi.x - along * nx, py = xi.y - along * ny, pz = xi.z - along * nz;
  const double before = xi.x * xi.x + xi.y * xi.y + xi.z * xi.z, after = px * px + py * py + pz * pz;
  const double keep = after > 0 ? sqrt(before / after) : 0.0;
  xi = {keep * px + s.vtx * dt, keep * py + s.vty * dt, keep * pz + s.vtz * dt};
  double ftx = -k_t * xi.x - s.gamma_t * s.vtx, fty = -k_t * xi.y - s.gamma_t * s.vty,
         ftz = -k_t * xi.z - s.gamma_t * s.vtz;
  const double trial = sqrt(ftx * ftx + fty * fty + ftz * ftz);
  if (trial > s.coulomb) {
    const double cap = s.coulomb / trial;
    ftx *= cap;
    fty *= cap;
    ftz *= cap;
    xi = {-(ftx + s.gamma_t * s.vtx) / k_t, -(fty + s.gamma_t * s.vty) / k_t, -(ftz + s.gamma_t * s.vtz) / k_t};
  }
  const double nfn = -s.fn;
  return {nfn * nx + ftx, nfn * ny + fty, nfn * nz + ftz, ny * ftz - nz * fty, nz * ftx - nx * ftz, nx * fty - ny * ftx};
}

}  // namespace drumseg::dem
