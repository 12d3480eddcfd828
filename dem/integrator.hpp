// The integrator: velocity Verlet, as the engine steps it. A step is a half kick of the velocities
// and spins by the forces and torques, a drift of the positions by the new velocities, the forces
// at the new positions, and a closing half kick; the engine fuses a step's closing half kick with
// the next one's opening half kick and drift in one pass over the grains (CpuBackend::advance), with
// the same arithmetic as the steps one by one.
//
// Always inlined, so that the per-grain loops that call them vectorise.
#pragma once

namespace drumseg::dem::verlet {

// v += h (1/m) F for the three components (h = dt / 2; for spins the inverse inertia and torque).
[[gnu::always_inline]] inline void half_kick(double& vx, double& vy, double& vz, double h, double inv_mass, double fx,
                                             double fy, double fz) {
  vx += h * inv_mass * fx;
  vy += h * inv_mass * fy;
  vz += h * inv_mass * fz;
}

// x + dt v.
[[gnu::always_inline]] inline double drift(double x, double dt, double v) { return x + dt * v; }

}  // namespace drumseg::dem::verlet
