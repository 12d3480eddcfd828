// The contact law's parameters: a per-pair coefficient table filled once at start for the scene's
// scaling and tangential modes, and the law for one contact (contact_force: the evaluator of
// dem/contact_law.hpp on doubles, whose header gives the equations). The paper prints
// "- gamma d(delta)/dt"; with that sign the dashpot feeds energy in (e = 1/0.9635), so here it
// opposes the approach. gamma_t as applied is gamma_t or its backward-Euler form (see Tangential).
#pragma once

#include "dem/contact_law.hpp"
#include "dem/scene.hpp"

#include <array>
#include <cmath>
#include <string>

namespace drumseg::dem {

enum Species : unsigned char { small = 0, large = 1 };
inline constexpr int species_count = 2;

// Coefficients of one kind of contact (a species pair, or a species against a wall).
struct PairCoefficients {
  double k = 0;        // N/m
  double gamma = 0;    // kg/s, normal dashpot
  double mu = 0;       // Coulomb friction
  double gamma_t = 0;  // kg/s, tangential regularisation as applied (after Tangential); the spring law's dashpot
  double k_t = 0;      // N/m, the spring law's tangential stiffness (0 under the paper's law)
};

// What a user is shown per pair by `drumseg contacts` (all derived from the table).
struct PairSummary {
  std::string name;  // SS, SL, LL, SW, LW
  double r_eff = 0, m_eff = 0;
  PairCoefficients c;
  double gamma_t_printed = 0;     // the scene's gamma_t before the tangential treatment
  double t_contact = 0;           // s, duration of a head-on collision (damped half period)
  double e_analytic = 0;          // restitution of the damped oscillator
  double dt_limit = 0;            // s, velocity-Verlet stability limit of this pair alone
  double tangential_stiffness = 0;  // gamma_t dt / m_t with the printed gamma_t
  double t_tangential = 0;          // s, the spring law's stuck tangential period 2 pi sqrt(m_t / k_t) (0: none)
};

struct ContactTable {
  std::array<std::array<PairCoefficients, species_count>, species_count> pair{};
  std::array<PairCoefficients, species_count> cylinder{};  // species against the drum's cylinder
  std::array<PairCoefficients, species_count> cap{};       // species against an end cap
  std::array<PairSummary, 5> summary{};  // SS, SL, LL, SW, LW
  double dt = 0;        // s, the run's time step
  double dt_limit = 0;  // s, the smallest pair stability limit
  double t_contact_min = 0;
  bool spring = false;  // the spring law (Tangential::spring): per-contact history
};

// Radius and mass of one species.
struct SpeciesProperties {
  std::array<double, species_count> radius{};
  std::array<double, species_count> mass{};
  double inv_mass(int s) const { return 1.0 / mass[s]; }
  double inv_inertia(int s) const { return 1.0 / (0.4 * mass[s] * radius[s] * radius[s]); }  // a solid sphere's
};
SpeciesProperties species_properties(const Scene& scene);

// Fills the table for the scene's scaling and tangential modes and chooses dt.
ContactTable make_contact_table(const Scene& scene);

// Damped-oscillator values for a linear spring-dashpot contact of effective mass m.
double contact_duration(double k, double gamma, double m);
double restitution(double k, double gamma, double m);
// gamma that gives restitution e for stiffness k and effective mass m.
double gamma_for_restitution(double k, double e, double m);
// Velocity-Verlet stability limit of the damped oscillator: (2/w0)(sqrt(1+z^2) - z).
double verlet_limit(double k, double gamma, double m);

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

// The force on grain i from one contact, and the tangential part that makes the torques.
// n points from i towards the other body; v is the velocity of i's contact point relative to
// the other body's contact point.
struct ContactForce {
  double fx, fy, fz;  // total force on i
  double tx, ty, tz;  // n x F_t: torque on i is R_i n x F_t, on j it is R_j n x F_t
  double fn;          // normal force (positive = repulsive)
};

inline ContactForce contact_force(const PairCoefficients& c, double delta, double nx, double ny,
                                  double nz, double vx, double vy, double vz) {
  const Sliding<double> s = normal_and_sliding(LawCoefficients<double>{c.k, c.gamma, c.mu, c.gamma_t}, delta, nx, ny,
                                               nz, vx, vy, vz);
  const LawForce<double> f = tangential_and_total(s, nx, ny, nz);
  return {f.fx, f.fy, f.fz, f.tx, f.ty, f.tz, s.fn};
}

// The spring law's force on i from one contact (spring_tangential_and_total), updating its spring xi
// over a step dt.
inline ContactForce spring_contact_force(const PairCoefficients& c, double delta, double nx, double ny, double nz,
                                         double vx, double vy, double vz, double dt, Spring& xi) {
  const Sliding<double> s = normal_and_sliding(LawCoefficients<double>{c.k, c.gamma, c.mu, c.gamma_t}, delta, nx, ny,
                                               nz, vx, vy, vz);
  const LawForce<double> f = spring_tangential_and_total(s, nx, ny, nz, c.k_t, dt, xi);
  return {f.fx, f.fy, f.fz, f.tx, f.ty, f.tz, s.fn};
}

}  // namespace drumseg::dem
