#include "dem/contact.hpp"

#include <algorithm>
#include <limits>
#include <numbers>

namespace drumseg::dem {

namespace {

// The sliding mode of a contact between solid spheres: a tangential impulse J changes the
// contact-point velocity by J (1/m_i + 1/m_j)(1 + R^2 m / I) = J (7/2) / m_eff.
constexpr double sliding_mass_factor = 2.0 / 7.0;

struct PairGeometry {
  double r_eff, m_eff;
};

PairGeometry pair_geometry(double ri, double mi, double rj, double mj) {
  return {ri * rj / (ri + rj), mi * mj / (mi + mj)};
}

// A wall is a body of infinite radius and mass.
PairGeometry wall_geometry(double ri, double mi) { return {ri, mi}; }

struct NormalCoefficients {
  double k, gamma;
};

NormalCoefficients normal_coefficients(const ContactSpec& c, PairGeometry g) {
  const double ratio = g.r_eff / c.r0;
  const double gamma_scaled = c.gamma0 * ratio * ratio;
  switch (c.scaling) {
    case Scaling::as_printed: return {c.k0 / ratio, gamma_scaled};
    case Scaling::consistent: return {c.k0 * ratio, gamma_scaled};
    case Scaling::exact_restitution: {
      const double k = c.k0 * ratio;
      return {k, gamma_for_restitution(k, c.restitution, g.m_eff)};
    }
  }
  return {0, 0};
}

}  // namespace

double contact_duration(double k, double gamma, double m) {
  const double w0sq = k / m, beta = gamma / (2 * m);
  const double wd2 = w0sq - beta * beta;
  return wd2 > 0 ? std::numbers::pi / std::sqrt(wd2) : std::numeric_limits<double>::infinity();
}

double restitution(double k, double gamma, double m) {
  const double tc = contact_duration(k, gamma, m);
  return std::isfinite(tc) ? std::exp(-gamma / (2 * m) * tc) : 0.0;
}

double gamma_for_restitution(double k, double e, double m) {
  const double l = -std::log(e);
  const double beta = l * std::sqrt(k / m) / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
  return 2 * m * beta;
}

double verlet_limit(double k, double gamma, double m) {
  const double w0 = std::sqrt(k / m);
  const double zeta = gamma / (2 * std::sqrt(k * m));
  return 2.0 / w0 * (std::sqrt(1 + zeta * zeta) - zeta);
}

SpeciesProperties species_properties(const Scene& scene) {
  SpeciesProperties p;
  p.radius = {scene.grains.small_radius, scene.grains.large_radius};
  for (int s = 0; s < species_count; ++s)
    p.mass[s] = scene.grains.density * 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[s], 3);
  return p;
}

ContactTable make_contact_table(const Scene& scene) {
  const SpeciesProperties sp = species_properties(scene);
  const ContactSpec& cs = scene.contact;
  ContactTable t;

  struct Entry {
    const char* name;
    PairGeometry g;
    double mu;
  };
  const auto& f = scene.friction;
  const std::array<Entry, 5> entries{{
      {"SS", pair_geometry(sp.radius[0], sp.mass[0], sp.radius[0], sp.mass[0]), f.SS},
      {"SL", pair_geometry(sp.radius[0], sp.mass[0], sp.radius[1], sp.mass[1]), f.SL},
      {"LL", pair_geometry(sp.radius[1], sp.mass[1], sp.radius[1], sp.mass[1]), f.LL},
      {"SW", wall_geometry(sp.radius[0], sp.mass[0]), f.SW},
      {"LW", wall_geometry(sp.radius[1], sp.mass[1]), f.LW},
  }};

  t.t_contact_min = std::numeric_limits<double>::infinity();
  t.dt_limit = std::numeric_limits<double>::infinity();
  for (size_t e = 0; e < entries.size(); ++e) {
    const NormalCoefficients nc = normal_coefficients(cs, entries[e].g);
    PairSummary& s = t.summary[e];
    s.name = entries[e].name;
    s.r_eff = entries[e].g.r_eff;
    s.m_eff = entries[e].g.m_eff;
    s.c = {nc.k, nc.gamma, entries[e].mu, cs.gamma_t};
    s.gamma_t_printed = cs.gamma_t;
    s.t_contact = contact_duration(nc.k, nc.gamma, s.m_eff);
    s.e_analytic = restitution(nc.k, nc.gamma, s.m_eff);
    s.dt_limit = verlet_limit(nc.k, nc.gamma, s.m_eff);
    t.t_contact_min = std::min(t.t_contact_min, s.t_contact);
    t.dt_limit = std::min(t.dt_limit, s.dt_limit);
  }
  t.dt = t.t_contact_min * scene.time.dt_fraction;

  t.spring = cs.tangential == Tangential::spring;
  for (PairSummary& s : t.summary) {
    const double m_t = sliding_mass_factor * s.m_eff;
    s.tangential_stiffness = cs.gamma_t * t.dt / m_t;
    if (cs.tangential == Tangential::implicit) s.c.gamma_t = cs.gamma_t / (1 + s.tangential_stiffness);
    if (t.spring) {
      // The stuck contact is an oscillator of mass m_t on k_t, damped by gamma_t^s: its Verlet limit
      // bounds dt too.
      s.c.k_t = cs.spring_stiffness_ratio * s.c.k;
      s.c.gamma_t = cs.spring_damping_ratio * s.c.gamma;
      s.t_tangential = 2 * std::numbers::pi * std::sqrt(m_t / s.c.k_t);
      s.dt_limit = std::min(s.dt_limit, verlet_limit(s.c.k_t, s.c.gamma_t, m_t));
      t.dt_limit = std::min(t.dt_limit, s.dt_limit);
    }
  }

  const auto& ss = t.summary;
  t.pair[small][small] = ss[0].c;
  t.pair[small][large] = t.pair[large][small] = ss[1].c;
  t.pair[large][large] = ss[2].c;
  t.cylinder = {ss[3].c, ss[4].c};
  t.cap = t.cylinder;
  t.cap[small].mu = scene.cap_friction_small();
  t.cap[large].mu = scene.cap_friction_large();
  return t;
}

}  // namespace drumseg::dem
