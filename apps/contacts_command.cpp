#include "apps/commands.hpp"

#include "dem/collision.hpp"
#include "dem/contact.hpp"
#include "dem/fill.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace drumseg::apps {

namespace {

struct ContactsOptions {
  std::string scene_path;
  std::vector<std::string> overrides;
  bool json = false;
  double speed = 0.2;
};

void print_contacts(const ContactsOptions& o) {
  const dem::Scene scene = dem::load_scene(o.scene_path, o.overrides);
  const dem::ContactTable t = dem::make_contact_table(scene);
  std::vector<dem::CollisionResult> sim;
  for (int k = 0; k < 5; ++k) sim.push_back(dem::simulate_collision(scene, static_cast<dem::PairKind>(k), o.speed));
  if (o.json) {
    std::printf("{\n  \"scaling\": \"%s\",\n  \"tangential\": \"%s\",\n  \"pairs\": {\n", dem::name(scene.contact.scaling),
                dem::name(scene.contact.tangential));
    for (int k = 0; k < 5; ++k) {
      const dem::PairSummary& p = t.summary[k];
      std::printf("    \"%s\": {\"r_eff\": %.10g, \"m_eff\": %.10g, \"k\": %.10g, \"gamma\": %.10g, \"mu\": %.10g, "
                  "\"gamma_t\": %.10g, \"gamma_t_applied\": %.10g, \"t_c\": %.10g, \"t_c_simulated\": %.10g, "
                  "\"e_analytic\": %.10g, \"e_simulated\": %.10g, \"dt_limit\": %.10g, "
                  "\"tangential_stiffness\": %.10g",
                  p.name.c_str(), p.r_eff, p.m_eff, p.c.k, p.c.gamma, p.c.mu, p.gamma_t_printed, p.c.gamma_t,
                  p.t_contact, sim[k].duration, p.e_analytic, sim[k].restitution, p.dt_limit, p.tangential_stiffness);
      // The spring law's own keys, under it alone (its gamma_t_applied is its dashpot gamma_t^s).
      if (t.spring) std::printf(", \"k_t\": %.10g, \"t_tangential\": %.10g", p.c.k_t, p.t_tangential);
      std::printf("}%s\n", k < 4 ? "," : "");
    }
    // What a run of this scene costs (scripts/reproduce.sh sizes its campaigns and fingerprints by it).
    const dem::GrainCounts n = dem::grain_counts(scene);
    const double steps_per_rotation = scene.drum.rotation_rate == 0 ? 0.0 : 1.0 / (std::abs(scene.drum.rotation_rate) * t.dt);
    std::printf("  },\n  \"dt\": %.10g,\n  \"dt_limit\": %.10g,\n  \"dt_over_limit\": %.10g,\n"
                "  \"run\": {\"n_small\": %lld, \"n_large\": %lld, \"length\": %.10g, \"rotations\": %.10g, "
                "\"steps_per_rotation\": %.10g, \"particle_steps\": %.10g}\n}\n",
                t.dt, t.dt_limit, t.dt / t.dt_limit, static_cast<long long>(n.small), static_cast<long long>(n.large),
                scene.drum.length, scene.time.rotations, steps_per_rotation,
                static_cast<double>(n.small + n.large) * scene.time.rotations * steps_per_rotation);
    return;
  }
  std::printf("contact law of %s: scaling = %s, tangential = %s, impact speed %.3g m/s\n", o.scene_path.c_str(),
              dem::name(scene.contact.scaling), dem::name(scene.contact.tangential), o.speed);
  std::printf("pair  R_eff[mm]  m_eff[kg]   k[N/m]    gamma[kg/s]  mu    t_c[ms]  t_c sim  e        e sim    "
              "dt_lim[ms]  gt*dt/m_t\n");
  for (int k = 0; k < 5; ++k) {
    const dem::PairSummary& p = t.summary[k];
    std::printf("%-4s  %9.3f  %10.4e  %8.2f  %11.4e  %4.2f  %7.4f  %7.4f  %7.5f  %7.5f  %10.4f  %9.2f\n",
                p.name.c_str(), p.r_eff * 1e3, p.m_eff, p.c.k, p.c.gamma, p.c.mu, p.t_contact * 1e3,
                sim[k].duration * 1e3, p.e_analytic, sim[k].restitution, p.dt_limit * 1e3, p.tangential_stiffness);
  }
  std::printf("dt = %.6g s = t_c,min (%.6g s) x %.6g;  dt_limit = %.6g s;  dt / dt_limit = %.4f\n", t.dt,
              t.t_contact_min, scene.time.dt_fraction, t.dt_limit, t.dt / t.dt_limit);
  if (!t.spring) {
    std::printf("tangential: gamma_t = %.4g kg/s; applied on S-S contacts as %.4g kg/s (%s)\n", scene.contact.gamma_t,
                t.summary[0].c.gamma_t,
                scene.contact.tangential == dem::Tangential::implicit ? "backward Euler on the sliding mode"
                                                                       : "explicit, as printed");
    return;
  }
  std::printf("tangential: spring with Coulomb cap, k_t = %.4g k, gamma_t^s = %.4g gamma (contact.gamma_t unused)\n",
              scene.contact.spring_stiffness_ratio, scene.contact.spring_damping_ratio);
  std::printf("pair  k_t[N/m]  gamma_t^s[kg/s]  T_t[ms] (stuck tangential period 2 pi sqrt(m_t / k_t), m_t = 2/7 m_eff)\n");
  for (const dem::PairSummary& p : t.summary)
    std::printf("%-4s  %8.3f  %15.4e  %7.4f\n", p.name.c_str(), p.c.k_t, p.c.gamma_t, p.t_tangential * 1e3);
}

}  // namespace

namespace {

void add_contacts(CLI::App& app) {
  auto opt = std::make_shared<ContactsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "contacts", "Per-pair contact parameters (k, gamma, mu, t_c, e) analytic and simulated, dt and its limit");
  cmd->add_option("scene", opt->scene_path, "Scene file (TOML)")->required();
  cmd->add_option("--set", opt->overrides, "Override a scene key: section.key=value (repeatable)");
  cmd->add_option("--speed", opt->speed, "Impact speed of the simulated collisions (m/s)")->check(CLI::PositiveNumber);
  cmd->add_flag("--json", opt->json, "Machine-readable output");
  cmd->callback([opt]() { guarded("contacts", [&] { print_contacts(*opt); }); });
}

const CommandRegistration registration{20, add_contacts};

}  // namespace

}  // namespace drumseg::apps
