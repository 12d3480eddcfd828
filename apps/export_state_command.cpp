#include "apps/commands.hpp"

#include "dem/contact.hpp"
#include "dem/data_file.hpp"
#include "dem/run.hpp"
#include "fields/h5.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <sstream>
#include <string>

namespace drumseg::apps {

namespace {

namespace h5 = fields::h5;

struct ExportOptions {
  std::string run;
  std::string output;
  int snapshot = -1;  // -1: the checkpoint
  int atom_types = 2;
  bool json = false;
};

struct Exported {
  dem::Particles p;
  dem::Scene scene;
  std::string source;  // the file and group the state came from
  double time = 0, rotations = 0;
  std::int64_t step = -1;  // the checkpoint's step; -1 for a snapshot
  bool settling = false;   // the checkpoint holds a state before rotation started
  bool has_spin = true;
};

template <class T>
std::vector<T> read_array(const h5::File& f, const std::string& path, std::size_t n) {
  std::vector<T> v = f.read<T>(path);
  if (v.size() != n) throw dem::RunError(f.path() + ": " + path + " holds " + std::to_string(v.size()) +
                                             " values for " + std::to_string(n) + " grains", dem::exit_bad_input);
  return v;
}

void set_species(dem::Particles& p, const dem::Scene& scene, const std::string& where) {
  const dem::SpeciesProperties sp = dem::species_properties(scene);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.species[i] >= dem::species_count)
      throw dem::RunError(where + ": an unknown species " + std::to_string(p.species[i]), dem::exit_bad_input);
    p.radius[i] = sp.radius[p.species[i]];
  }
}

Exported from_checkpoint(const std::string& run) {
  const std::string ck = dem::checkpoint_path(run);
  if (!std::filesystem::exists(ck)) throw dem::RunError(ck + ": no checkpoint (export a snapshot with --snapshot N)", dem::exit_bad_input);
  const h5::File f = h5::File::open(ck, h5::File::Mode::read_only);
  Exported e;
  e.source = ck;
  e.scene = dem::parse_scene(f.read_string("/state/scene"), {}, ck + ":/state/scene");
  dem::Particles& p = e.p;
  p.x = f.read<double>("/state/x");
  const std::size_t n = p.x.size();
  p.resize(n);
  std::vector<double>* arrays[] = {&p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz};
  const char* names[] = {"y", "z", "vx", "vy", "vz", "wx", "wy", "wz"};
  for (int k = 0; k < 8; ++k) *arrays[k] = read_array<double>(f, std::string("/state/") + names[k], n);
  p.species = read_array<std::uint8_t>(f, "/state/species", n);
  p.id = read_array<std::int64_t>(f, "/state/id", n);
  set_species(p, e.scene, ck);
  e.step = f.attr_int("/state", "step");
  e.settling = f.attr_int("/state", "settling") != 0;
  const double dt = dem::make_contact_table(e.scene).dt;
  e.time = e.settling ? 0 : e.step * dt;
  e.rotations = e.time * std::abs(e.scene.drum.rotation_rate);
  return e;
}

Exported from_snapshot(const std::string& run, int index) {
  const h5::File f = h5::File::open(run, h5::File::Mode::read_only);
  std::ostringstream g;
  g << "/snapshots/" << std::setw(5) << std::setfill('0') << index;
  if (!f.exists(g.str())) {
    const std::size_t count = f.exists("/snapshots") ? f.children("/snapshots").size() : 0;
    throw dem::RunError(run + ": --snapshot " + std::to_string(index) + ": no such snapshot (the run file holds " +
                            std::to_string(count) + ")",
                        dem::exit_bad_input);
  }
  Exported e;
  e.source = run + ":" + g.str();
  e.scene = dem::parse_scene(f.read_string("/scene/toml"), {}, run + ":/scene/toml");
  dem::Particles& p = e.p;
  p.x = f.read<double>(g.str() + "/x");
  const std::size_t n = p.x.size();
  p.resize(n);
  std::vector<double>* arrays[] = {&p.y, &p.z, &p.vx, &p.vy, &p.vz};
  const char* names[] = {"y", "z", "vx", "vy", "vz"};
  for (int k = 0; k < 5; ++k) *arrays[k] = read_array<double>(f, g.str() + "/" + names[k], n);
  p.species = read_array<std::uint8_t>(f, g.str() + "/species", n);
  p.id = read_array<std::int64_t>(f, g.str() + "/id", n);
  set_species(p, e.scene, e.source);
  e.time = f.attr_double(g.str(), "time");
  e.rotations = f.attr_double(g.str(), "rotations");
  e.has_spin = false;
  return e;
}

void export_state(const ExportOptions& o) {
  Exported e = o.snapshot >= 0 ? from_snapshot(o.run, o.snapshot) : from_checkpoint(o.run);
  std::int64_t n_small = 0;
  for (const unsigned char s : e.p.species) n_small += s == dem::small;
  const std::int64_t n_large = static_cast<std::int64_t>(e.p.size()) - n_small;
  const double dt = dem::make_contact_table(e.scene).dt;
  std::ostringstream title;
  title << std::setprecision(10) << "drumseg export-state of " << e.source << " at rotation " << e.rotations
        << (e.settling ? " (before rotation)" : "") << ", dt " << std::setprecision(17) << dt << std::setprecision(10)
        << ": types 1 = small (R = " << e.scene.grains.small_radius << " m), 2 = large (R = "
        << e.scene.grains.large_radius << " m)" << (e.has_spin ? "" : "; angular velocities unknown, written as 0");
  std::string t = title.str();
  for (char& c : t)
    if (c == '\n' || c == '\r') c = ' ';
  dem::write_data_file(o.output, e.p, e.scene, o.atom_types, t);
  if (o.json) {
    std::printf("{\"output\": \"%s\", \"source\": \"%s\", \"grains\": %zu, \"small\": %lld, \"large\": %lld, "
                "\"rotations\": %.17g, \"time\": %.17g, \"dt\": %.17g, \"angular_velocities\": %s, \"before_rotation\": %s, "
                "\"scene\": {\"drum_radius\": %.17g, \"drum_length\": %.17g, \"rotation_rate\": %.17g, \"gravity\": %.17g, "
                "\"small_radius\": %.17g, \"large_radius\": %.17g, \"density\": %.17g, \"skin\": %.17g, \"slices\": %d}}\n",
                o.output.c_str(), e.source.c_str(), e.p.size(), static_cast<long long>(n_small),
                static_cast<long long>(n_large), e.rotations, e.time, dt, e.has_spin ? "true" : "false",
                e.settling ? "true" : "false", e.scene.drum.radius, e.scene.drum.length, e.scene.drum.rotation_rate,
                e.scene.drum.gravity, e.scene.grains.small_radius, e.scene.grains.large_radius, e.scene.grains.density,
                e.scene.neighbour.skin, e.scene.slice_count());
  } else {
    std::printf("drumseg export-state: wrote %zu grains (%lld small, %lld large) of %s at rotation %.6g to %s%s%s\n",
                e.p.size(), static_cast<long long>(n_small), static_cast<long long>(n_large), e.source.c_str(),
                e.rotations, o.output.c_str(), e.settling ? " (the state before rotation started)" : "",
                e.has_spin ? "" : "; snapshots hold no angular velocities: written as 0");
  }
}

void add_export_state(CLI::App& app) {
  auto opt = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export-state", "Write a run's state as a LAMMPS/LIGGGHTS data file (atom_style sphere/granular, with velocities)");
  cmd->add_option("run", opt->run, "Run file (HDF5); its checkpoint RUN.ckpt is read unless --snapshot is given")
      ->required();
  cmd->add_option("output", opt->output, "Data file to write (read_data; types 1 = small, 2 = large)")->required();
  cmd->add_option("--snapshot", opt->snapshot, "Export snapshot N of the run file instead (angular velocities 0)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--atom-types", opt->atom_types, "Atom types the header declares (LIGGGHTS needs 3: a wall type)")
      ->check(CLI::Range(2, 1000));
  cmd->add_flag("--json", opt->json, "Machine-readable output");
  cmd->callback([opt]() { guarded("export-state", [&] { export_state(*opt); }); });
}

const CommandRegistration registration{15, add_export_state};

}  // namespace

}  // namespace drumseg::apps
