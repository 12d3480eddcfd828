// The scene: everything a DEM run needs, read from a TOML file (SI units throughout).
// Every key is documented in examples/README.md; unknown keys and out-of-range values are
// rejected with the key's path (SceneError), and `--set section.key=value` overrides any key.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace drumseg::dem {

class SceneError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// How the pair stiffness and dashpot are scaled with the effective radius (DESIGN.md).
enum class Scaling {
  as_printed,         // k = k0 R0/Reff, gamma = gamma0 Reff^2/R0^2 (the paper's printed formula)
  consistent,         // k = k0 Reff/R0, gamma = gamma0 Reff^2/R0^2 (t_c ~ 1-2 ms as the paper says)
  exact_restitution,  // k as consistent, gamma solved per pair for the requested restitution
};

// How the stiff viscous branch gamma_t |v_s| of the tangential law is integrated.
enum class Tangential {
  implicit,  // backward Euler on the pair's sliding mode: gamma_t / (1 + gamma_t dt / m_t)
  explicit_, // the printed law evaluated explicitly (chatters when gamma_t dt / m_t > 2)
  spring,    // not the paper's law: a tangential spring with a Coulomb cap and per-contact history
};

enum class Axis { caps, periodic };

struct DrumSpec {
  double radius = 0.096;        // m
  double length = 0.40;         // m
  double rotation_rate = 0.5;   // rev/s, about +z
  double fill_fraction = 0.19;  // bed volume (solid / 0.6) over drum volume; used without counts
  Axis axis = Axis::caps;
  bool caps_rotate = true;      // end caps turn with the cylinder
  double gravity = 9.81;        // m/s^2, along -y
};

struct GrainSpec {
  double small_radius = 2.4e-3;  // m
  double large_radius = 4.8e-3;  // m
  double density = 600.0;        // kg/m^3
  double volume_ratio = 1.0;     // total small volume / total large volume
  std::int64_t n_small = 0;      // both > 0: exact counts, overriding fill_fraction
  std::int64_t n_large = 0;
};

struct ContactSpec {
  Scaling scaling = Scaling::consistent;
  double k0 = 400.0;          // N/m
  double gamma0 = 0.012;      // kg/s
  double r0 = 4.0e-3;         // m
  double gamma_t = 6.0;       // kg/s
  double restitution = 0.9;   // exact_restitution only
  Tangential tangential = Tangential::implicit;
  // tangential = spring only (docs/physics.md): k_t / k and gamma_t^s / gamma per pair. 2/7 gives the
  // stuck contact's tangential mode (mass 2/7 m_eff) the normal mode's frequency and damping ratio.
  double spring_stiffness_ratio = 2.0 / 7.0;
  double spring_damping_ratio = 2.0 / 7.0;
};

struct FrictionSpec {
  double SS = 0.5, LL = 0.5, SL = 0.5, SW = 0.5, LW = 0.5;
  double S_cap = -1.0, L_cap = -1.0;  // end caps; negative = same as SW / LW
};

struct TimeSpec {
  double dt_fraction = 1.0 / 30.0;  // dt = shortest pair collision time x this
  double rotations = 100.0;         // after settling
  bool allow_unstable = false;
  // Instability guard: an overlap beyond this fraction of the smaller radius stops the run.
  // The paper's soft springs reach 0.2 at a relative impact speed of 1.1 m/s (S-S), which
  // pouring and the flowing layer do reach; a step past the stability limit gives overlaps
  // far above 1 within a few steps.
  double max_overlap = 0.5;
};

struct FillSpec {
  double insert_solid_fraction = 0.3;  // solid fraction of the loose random insertion region
  double settle_energy = 1e-9;         // J per grain: settled when mean KE falls below
  double max_settle_time = 3.0;        // s of simulated time
};

struct NeighbourSpec {
  double skin = 2.0e-3;  // m
};

struct OutputSpec {
  int slices = 0;                   // 0 = length / small diameter
  double sample_interval = 0.1;     // rotations
  double snapshot_interval = 5.0;   // rotations
  double checkpoint_interval = 1.0; // rotations
  double core_fraction = 0.3;       // share of the bed's solid volume nearest its centre = core
  double label_time = 0.0;          // rotation at which every grain gets its tracking label
  int label_bins = 3;               // labels = axial bin (of this many) a grain sits in then
};

// Where the grains come from: poured and settled (the default), or read from a LAMMPS/LIGGGHTS
// data file (dem/data_file.hpp), which replaces pouring; settling is then optional.
struct InitialSpec {
  std::string from;     // data file path (relative to the working directory); empty = pour
  bool settle = false;  // settle the file's grains (drum at rest) before rotation starts
};

struct Scene {
  std::uint64_t seed = 1;
  DrumSpec drum;
  GrainSpec grains;
  ContactSpec contact;
  FrictionSpec friction;
  TimeSpec time;
  FillSpec fill;
  NeighbourSpec neighbour;
  OutputSpec output;
  InitialSpec initial;
  std::string source_text;  // the TOML text as given (with overrides applied), for /scene

  double cap_friction_small() const { return friction.S_cap < 0 ? friction.SW : friction.S_cap; }
  double cap_friction_large() const { return friction.L_cap < 0 ? friction.LW : friction.L_cap; }
  int slice_count() const;
};

// Parses TOML text; `overrides` are "section.key=value" strings applied before validation.
// `origin` names the file in error messages.
Scene parse_scene(const std::string& toml_text, const std::vector<std::string>& overrides,
                  const std::string& origin);
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides);

// Canonical TOML of every key with its value (what the run file stores as /scene).
std::string to_toml(const Scene& scene);

// Every key as ("section.key", TOML literal of its value), in to_toml's order; the run file
// stores each as an attribute of /scene.
std::vector<std::pair<std::string, std::string>> scene_keys(const Scene& scene);

const char* name(Scaling s);
const char* name(Tangential t);
const char* name(Axis a);

}  // namespace drumseg::dem
