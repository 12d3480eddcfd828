#include "dem/run.hpp"

#include "dem/data_file.hpp"
#include "dem/engine.hpp"
#include "dem/fill.hpp"
#include "dem/observe.hpp"
#include "dem/ranks.hpp"
#include "dem/slab_backend.hpp"
#include "fields/h5.hpp"
#include "fields/metrics.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <ostream>
#include <sstream>

namespace drumseg::dem {

namespace h5 = fields::h5;

namespace {

std::atomic<bool> stop_requested{false};

constexpr std::int64_t checkpoint_format = 1;

// The most steps the run loop hands the engine at once (Engine::advance). Each stretch costs one
// pass over the grains more than the steps would alone, under 1 % of them at this length.
constexpr std::int64_t stretch_steps = 128;

// Intervals in rotations become whole numbers of sample intervals, and those whole numbers of
// steps, so that every run (and every resumed run) records its frames on the same grid and
// ends on a frame.
struct Schedule {
  double steps_per_rotation = 0;
  std::int64_t total = 0, sample = 0, snapshot = 0, checkpoint = 0, label = 0;

  Schedule(const Scene& s, double dt) {
    steps_per_rotation = 1.0 / (std::abs(s.drum.rotation_rate) * dt);
    const double interval = s.output.sample_interval;
    sample = std::max<std::int64_t>(1, std::llround(interval * steps_per_rotation));
    const auto samples = [&](double rotations) { return std::llround(rotations / interval); };
    total = samples(s.time.rotations) * sample;
    snapshot = std::max<std::int64_t>(1, samples(s.output.snapshot_interval)) * sample;
    checkpoint = std::max<std::int64_t>(1, samples(s.output.checkpoint_interval)) * sample;
    label = samples(s.output.label_time) * sample;
  }
  double rotations(std::int64_t step) const { return step / steps_per_rotation; }
};

const char* const slice_fields[] = {"n_small",      "n_large",       "n_small_core",
                                    "n_large_core", "n_small_shell", "n_large_shell"};
// kinetic_energy is translational + rotational; kinetic_translational is the translational part
// alone (what other codes' "ke" reports).
const char* const series_names[] = {"time",        "rotations", "kinetic_energy", "contacts",
                                    "max_overlap", "delta_seg", "delta_left",     "delta_right",
                                    "rsi",         "com_angle", "core_small",     "shell_small",
                                    "kinetic_translational"};
constexpr int series_count = static_cast<int>(std::size(series_names));

std::vector<std::string> appendable_paths() {
  std::vector<std::string> paths = {"/fields/t", "/fields/rotations", "/fields/angle"};
  for (const char* f : slice_fields) paths.push_back(std::string("/fields/") + f);
  for (const char* s : series_names) paths.push_back(std::string("/series/") + s);
  return paths;
}

std::string now_iso() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::string machine_description() {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  std::string cpu;
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return std::string(host) + "; " + cpu;
}

void write_scene(h5::File& f, const Scene& scene, int threads) {
  f.write_string("/scene/toml", to_toml(scene));
  f.write_string("/scene/source", scene.source_text);
  for (const auto& [key, literal] : scene_keys(scene)) {
    char* end = nullptr;
    const double v = std::strtod(literal.c_str(), &end);
    if (end && *end == '\0' && !literal.empty())
      f.set_attr("/scene", key, v);
    else
      f.set_attr("/scene", key, literal);
  }
  f.set_attr("/scene", "program_version", std::string(DRUMSEG_VERSION));
  f.set_attr("/scene", "git_commit", std::string(DRUMSEG_GIT_COMMIT));
  f.set_attr("/scene", "output_version", run_output_version);
  f.set_attr("/scene", "date", now_iso());
  f.set_attr("/scene", "threads", static_cast<std::int64_t>(threads));
  f.set_attr("/scene", "machine", machine_description());
}

void create_layout(h5::File& f, const Scene& scene, const ContactTable& table) {
  const int nz = scene.slice_count();
  std::vector<double> z(nz);
  for (int s = 0; s < nz; ++s) z[s] = (s + 0.5) * scene.drum.length / nz;
  f.write("/fields/z", z);
  f.set_attr("/fields/z", "unit", std::string("m"));
  f.create_appendable<double>("/fields/t", 1);
  f.set_attr("/fields/t", "unit", std::string("s since rotation started"));
  f.create_appendable<double>("/fields/rotations", 1);
  f.create_appendable<double>("/fields/angle", nz);
  f.set_attr("/fields/angle", "unit", std::string("rad"));
  for (const char* name : slice_fields) f.create_appendable<std::int32_t>(std::string("/fields/") + name, nz);
  for (const char* name : series_names) f.create_appendable<double>(std::string("/series/") + name, 1);
  f.set_attr("/series/kinetic_energy", "unit", std::string("J"));
  f.set_attr("/series/kinetic_translational", "unit", std::string("J"));
  f.set_attr("/series/max_overlap", "unit", std::string("fraction of the smaller radius"));
  f.set_attr("/fields", "dt", table.dt);
  f.set_attr("/fields", "core_fraction", scene.output.core_fraction);
  f.set_attr("/fields", "core_geometry",
             std::string("per slice: the grains of smallest Mahalanobis distance from the centroid of the slice's "
                         "and its two neighbours' bed cross-section (volume weighted), holding core_fraction of "
                         "the slice's solid volume"));
}

void append_frame(h5::File& f, const Observation& o, const Engine& e, double t, double rot) {
  const SliceFrame& s = o.slices;
  f.append_row("/fields/t", &t, 1);
  f.append_row("/fields/rotations", &rot, 1);
  f.append_row("/fields/angle", s.angle);
  const std::vector<std::int32_t>* cols[] = {&s.n_small,      &s.n_large,       &s.n_small_core,
                                             &s.n_large_core, &s.n_small_shell, &s.n_large_shell};
  for (int k = 0; k < 6; ++k) f.append_row(std::string("/fields/") + slice_fields[k], *cols[k]);
  const std::vector<double> small(s.n_small.begin(), s.n_small.end());
  const fields::Segregation seg = fields::segregation(small);
  const ContactStats cs = e.contact_stats();
  const double values[] = {t,         rot,           o.bed.kinetic, static_cast<double>(cs.contacts),
                           cs.max_overlap, seg.total, seg.left,      seg.right,
                           o.bed.rsi, o.bed.com_angle, o.bed.core_small, o.bed.shell_small,
                           e.energy().translational};
  static_assert(std::size(values) == series_count);
  for (int k = 0; k < series_count; ++k) f.append_row(std::string("/series/") + series_names[k], &values[k], 1);
  f.flush();
}

std::string snapshot_group(std::int64_t index) {
  std::ostringstream os;
  os << "/snapshots/" << std::setw(5) << std::setfill('0') << index;
  return os.str();
}

void write_snapshot(h5::File& f, std::int64_t index, const Particles& p, double t, double rot) {
  const std::string g = snapshot_group(index);
  f.write(g + "/x", p.x);
  f.write(g + "/y", p.y);
  f.write(g + "/z", p.z);
  f.write(g + "/vx", p.vx);
  f.write(g + "/vy", p.vy);
  f.write(g + "/vz", p.vz);
  f.write(g + "/radius", p.radius);
  f.write(g + "/species", p.species);
  f.write(g + "/id", p.id);
  f.write(g + "/label", p.label);
  f.set_attr(g, "time", t);
  f.set_attr(g, "rotations", rot);
  f.flush();
}

// Every grain, small and large, is labelled by the axial bin it sits in (0..bins-1).
void label_grains(Particles& p, int bins, double length) {
  for (std::size_t i = 0; i < p.size(); ++i) p.label[i] = slice_of(p.z[i], bins, length);
}

struct Progress {
  std::int64_t frames = 0, snapshots = 0;
  bool labelled = false;
  bool settling = false;  // the checkpoint holds the poured, not yet settled, state
};

// Whether every object of a run file can be read (what a kill during a write may break).
bool h5_readable(const std::string& path) {
  try {
    const h5::File f = h5::File::open(path, h5::File::Mode::read_only);
    for (const std::string& g : {std::string("/fields"), std::string("/series")})
      if (f.exists(g))
        for (const std::string& name : f.children(g)) f.read<double>(g + "/" + name);
    if (f.exists("/snapshots"))
      for (const std::string& snap : f.children("/snapshots"))
        for (const std::string& name : f.children("/snapshots/" + snap)) f.read<double>("/snapshots/" + snap + "/" + name);
    return true;
  } catch (const h5::Error&) {
    return false;
  }
}

// HDF5 has no journal: a process killed while the library writes metadata (a flush, a new
// snapshot group) can leave the run file unreadable, about once in a few hundred random kills of
// a run that flushes every 100 steps. So each checkpoint first keeps a whole copy of the flushed
// run file, RUN.h5.safe, and --resume falls back to it: frames up to the checkpoint are never lost.
void keep_safe_copy(h5::File& run) {
  run.flush();
  const std::string safe = safe_copy_path(run.path());
  std::filesystem::copy_file(run.path(), safe + ".tmp", std::filesystem::copy_options::overwrite_existing);
  std::filesystem::rename(safe + ".tmp", safe);
}

// The spring law's contact history in a checkpoint (/state/spring_*, under that law alone, so the
// other laws' checkpoints are as before): the live pair springs, one row each (the owner by its index
// in /state's order, the partner's id, the step that last used it, the spring), and every grain's
// springs against the cylinder and the two caps, nine values a grain.
void write_history(h5::File& f, const Engine& e) {
  const std::vector<ContactHistory::Row> rows = e.history().rows(e.step_count());
  std::vector<std::int64_t> owner, partner, step;
  std::vector<double> xi;
  for (const ContactHistory::Row& r : rows) {
    owner.push_back(r.owner);
    partner.push_back(r.partner);
    step.push_back(r.step);
    xi.insert(xi.end(), {r.xi.x, r.xi.y, r.xi.z});
  }
  std::vector<double> walls;
  for (std::size_t g = 0; g < e.particles().size(); ++g) {
    const ContactHistory::WallSprings& w = e.history().walls(g);
    for (const Spring& s : {w.cylinder, w.low, w.high}) walls.insert(walls.end(), {s.x, s.y, s.z});
  }
  f.set_attr("/state", "spring_rows", static_cast<std::int64_t>(rows.size()));
  if (!rows.empty()) {
    f.write("/state/spring_owner", owner);
    f.write("/state/spring_partner", partner);
    f.write("/state/spring_step", step);
    f.write("/state/spring_xi", xi);
  }
  f.write("/state/wall_springs", walls);
}

// A checkpoint's contact history for n grains (write_history), set in the engine before its restore.
void read_history(const h5::File& f, Engine& e, std::size_t n) {
  if (!f.has_attr("/state", "spring_rows"))
    throw RunError(f.path() + ": the checkpoint holds no contact history, which contact.tangential = \"spring\" needs",
                   exit_bad_input);
  const std::size_t count = static_cast<std::size_t>(f.attr_int("/state", "spring_rows"));
  std::vector<std::int64_t> owner, partner, step;
  std::vector<double> xi;
  if (count > 0) {
    owner = f.read<std::int64_t>("/state/spring_owner");
    partner = f.read<std::int64_t>("/state/spring_partner");
    step = f.read<std::int64_t>("/state/spring_step");
    xi = f.read<double>("/state/spring_xi");
  }
  const std::vector<double> walls = f.read<double>("/state/wall_springs");
  if (owner.size() != count || partner.size() != count || step.size() != count || xi.size() != 3 * count ||
      walls.size() != 9 * n)
    throw RunError(f.path() + ": /state/spring_* and /state/wall_springs do not match their counts", exit_bad_input);
  std::vector<ContactHistory::Row> rows(count);
  for (std::size_t k = 0; k < count; ++k) rows[k] = {owner[k], partner[k], step[k], {xi[3 * k], xi[3 * k + 1], xi[3 * k + 2]}};
  std::vector<ContactHistory::WallSprings> held(n);
  for (std::size_t g = 0; g < n; ++g) {
    const double* w = walls.data() + 9 * g;
    held[g] = {{w[0], w[1], w[2]}, {w[3], w[4], w[5]}, {w[6], w[7], w[8]}};
  }
  ContactHistory h;
  try {
    h.assign(n, rows, std::move(held));
  } catch (const std::invalid_argument& err) {
    throw RunError(f.path() + ": " + err.what(), exit_bad_input);
  }
  e.set_history(std::move(h));
}

Particles load_particles(const h5::File& f, const Engine& engine);

// The engine restored from a checkpoint's state; false as Engine::restore.
bool restore_engine(const h5::File& c, Engine& engine) {
  Particles p = load_particles(c, engine);
  if (engine.config().table.spring) read_history(c, engine, p.size());
  return engine.restore(std::move(p), c.read<double>("/state/ref_x"), c.read<double>("/state/ref_y"),
                        c.read<double>("/state/ref_z"), c.attr_int("/state", "step"));
}

void write_checkpoint(h5::File& run, const Engine& e, const Scene& scene, const Progress& pr) {
  keep_safe_copy(run);
  const std::string run_file = run.path();
  const std::string final_path = checkpoint_path(run_file);
  const std::string tmp = final_path + ".tmp";
  {
    h5::File f = h5::File::create(tmp);
    const Particles& p = e.particles();
    const std::pair<const char*, const std::vector<double>*> arrays[] = {
        {"x", &p.x},   {"y", &p.y},   {"z", &p.z},   {"vx", &p.vx}, {"vy", &p.vy},
        {"vz", &p.vz}, {"wx", &p.wx}, {"wy", &p.wy}, {"wz", &p.wz}, {"fx", &p.fx},
        {"fy", &p.fy}, {"fz", &p.fz}, {"tx", &p.tx}, {"ty", &p.ty}, {"tz", &p.tz},
        {"ref_x", &e.reference_x()}, {"ref_y", &e.reference_y()}, {"ref_z", &e.reference_z()}};
    for (const auto& [name, v] : arrays) f.write(std::string("/state/") + name, *v);
    f.write("/state/species", p.species);
    f.write("/state/id", p.id);
    f.write("/state/label", p.label);
    if (e.config().table.spring) write_history(f, e);
    f.set_attr("/state", "format", checkpoint_format);
    f.set_attr("/state", "step", e.step_count());
    f.set_attr("/state", "frames", pr.frames);
    f.set_attr("/state", "snapshots", pr.snapshots);
    f.set_attr("/state", "labelled", static_cast<std::int64_t>(pr.labelled));
    f.set_attr("/state", "settling", static_cast<std::int64_t>(pr.settling));
    f.write_string("/state/scene", to_toml(scene));
    f.close();
  }
  std::filesystem::rename(tmp, final_path);
}

// The scene of a resumed run must be the run's own, except for how long it runs.
void check_same_scene(const Scene& stored, const Scene& given, const std::string& run_file) {
  const auto a = scene_keys(stored), b = scene_keys(given);
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) {
    if (a[k].first == "time.rotations") continue;
    if (a[k].second != b[k].second)
      throw RunError(run_file + ": cannot resume: " + a[k].first + " is " + b[k].second +
                         " in the scene but " + a[k].second + " in the run",
                     exit_bad_input);
  }
}

Particles load_particles(const h5::File& f, const Engine& engine) {
  Particles p;
  p.x = f.read<double>("/state/x");
  p.resize(p.x.size());
  std::vector<double>* arrays[] = {&p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz,
                                   &p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz};
  const char* names[] = {"y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "fx", "fy", "fz", "tx", "ty", "tz"};
  for (int k = 0; k < 14; ++k) {
    *arrays[k] = f.read<double>(std::string("/state/") + names[k]);
    if (arrays[k]->size() != p.size()) throw RunError(f.path() + ": /state arrays differ in length", exit_bad_input);
  }
  p.species = f.read<std::uint8_t>("/state/species");
  p.id = f.read<std::int64_t>("/state/id");
  p.label = f.read<std::int32_t>("/state/label");
  const SpeciesProperties& sp = engine.config().species;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int s = p.species[i];
    if (s >= species_count) throw RunError(f.path() + ": /state/species holds an unknown species", exit_bad_input);
    p.radius[i] = sp.radius[s];
    p.inv_mass[i] = sp.inv_mass(s);
    p.inv_inertia[i] = sp.inv_inertia(s);
  }
  return p;
}

// NaN, an overlap beyond the law's range, or grains far faster than the drum can make them.
std::string instability(const Engine& e, const Scene& scene, double max_overlap, bool full_scan) {
  if (!(max_overlap <= scene.time.max_overlap)) {
    std::ostringstream os;
    os << "overlap above time.max_overlap = " << scene.time.max_overlap << " of a radius: " << e.describe_worst_contact();
    return os.str();
  }
  if (!full_scan) return {};
  const Particles& p = e.particles();
  const double wall_speed = 2 * std::numbers::pi * std::abs(scene.drum.rotation_rate) * scene.drum.radius;
  const double fall_speed = std::sqrt(2 * scene.drum.gravity * 2 * scene.drum.radius);
  const double limit = 10 * std::max(wall_speed, fall_speed) + 1.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double v2 = p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
    if (!std::isfinite(p.x[i] + p.y[i] + p.z[i] + v2)) return "a grain's state is not finite (NaN)";
    if (v2 > limit * limit) {
      std::ostringstream os;
      os << "runaway energy: a grain moves at " << std::setprecision(3) << std::sqrt(v2) << " m/s (limit " << limit << ")";
      return os.str();
    }
  }
  return {};
}

std::string duration_text(double seconds) {
  std::ostringstream os;
  if (!std::isfinite(seconds)) return "?";
  const long s = std::lround(seconds);
  if (s >= 3600) os << s / 3600 << "h" << std::setw(2) << std::setfill('0') << (s % 3600) / 60 << "m";
  else if (s >= 60) os << s / 60 << "m" << std::setw(2) << std::setfill('0') << s % 60 << "s";
  else os << s << "s";
  return os.str();
}


// A new run file appears whole: scene and layout are written to a temporary file, flushed and
// renamed, so a kill never leaves a run file without its layout.
h5::File create_run_file(const RunOptions& opt, const Scene& scene, const Engine& engine) {
  if (std::filesystem::exists(opt.output) && !opt.overwrite)
    throw RunError(opt.output + ": exists; continue it with --resume or replace it with --overwrite", exit_bad_input);
  // A stale checkpoint must never be resumed into the new run file.
  std::filesystem::remove(checkpoint_path(opt.output));
  std::filesystem::remove(safe_copy_path(opt.output));
  const std::string tmp = opt.output + ".tmp";
  {
    h5::File f = h5::File::create(tmp);
    write_scene(f, scene, engine.threads());
    create_layout(f, scene, engine.config().table);
    f.close();
  }
  std::filesystem::rename(tmp, opt.output);
  return h5::File::open(opt.output, h5::File::Mode::read_write);
}

// Restores the engine and the progress from a run file's checkpoint (on every rank).
void read_checkpoint(const std::string& run_file, const Scene& scene, Engine& engine, Progress& pr, std::ostream& log) {
  const std::string ck = checkpoint_path(run_file);
  if (!std::filesystem::exists(ck)) throw RunError(ck + ": no checkpoint to resume from", exit_bad_input);
  const h5::File c = h5::File::open(ck, h5::File::Mode::read_only);
  if (c.attr_int("/state", "format") != checkpoint_format)
    throw RunError(ck + ": unknown checkpoint format", exit_bad_input);
  check_same_scene(parse_scene(c.read_string("/state/scene"), {}, ck), scene, run_file);
  pr.frames = c.attr_int("/state", "frames");
  pr.snapshots = c.attr_int("/state", "snapshots");
  pr.labelled = c.attr_int("/state", "labelled") != 0;
  pr.settling = c.attr_int("/state", "settling") != 0;
  if (!restore_engine(c, engine))
    log << "drumseg run: " << ck
        << ": its grains are not in this version's list order (another version wrote it): sorted again, the run "
           "goes on, but not bitwise as if never stopped\n";
}

// Opens a run file to resume it and cuts it back to the frames and snapshots its checkpoint knew
// (read_checkpoint's progress, at the engine's step).
h5::File reopen_run_file(const std::string& run_file, const Scene& scene, const Engine& engine, const Progress& pr) {
  if (!h5_readable(run_file) && std::filesystem::exists(safe_copy_path(run_file)))
    std::filesystem::copy_file(safe_copy_path(run_file), run_file, std::filesystem::copy_options::overwrite_existing);
  h5::File file = h5::File::open(run_file, h5::File::Mode::read_write);
  const std::int64_t version =
      file.has_attr("/scene", "output_version") ? file.attr_int("/scene", "output_version") : 1;
  if (version != run_output_version)
    throw RunError(run_file + ": cannot resume: its frames were recorded by run output version " +
                       std::to_string(version) + ", this program records version " +
                       std::to_string(run_output_version) + " (the frames would not be one data set)",
                   exit_bad_input);
  for (const std::string& path : appendable_paths()) file.truncate_rows(path, static_cast<hsize_t>(pr.frames));
  if (file.exists("/snapshots"))
    for (const std::string& name : file.children("/snapshots"))
      if (std::stoll(name) >= pr.snapshots) file.remove("/snapshots/" + name);
  file.write_string("/scene/toml", to_toml(scene));
  file.set_attr("/scene", "time.rotations", scene.time.rotations);
  const std::string resumed = file.has_attr("/scene", "resumed_by") ? file.attr_string("/scene", "resumed_by") + "; " : "";
  file.set_attr("/scene", "resumed_by",
                resumed + std::string(DRUMSEG_GIT_COMMIT) + " at step " + std::to_string(engine.step_count()));
  file.flush();
  return file;
}

// The run file, opened by `open` on the writing rank alone (ranks::writer; nullptr elsewhere). A
// RunError or HDF5 error there is thrown on every rank, which would otherwise wait for the writer.
template <class Open>
std::unique_ptr<h5::File> writer_file(Open&& open) {
  std::unique_ptr<h5::File> file;
  std::string failure;
  if (ranks::writer()) {
    try {
      file = std::make_unique<h5::File>(open());
    } catch (const RunError& e) {
      failure = std::to_string(e.exit_code()) + " " + e.what();
    } catch (const h5::Error& e) {
      failure = std::to_string(exit_bad_input) + " " + e.what();
    }
  }
  failure = ranks::broadcast(failure);
  if (!failure.empty()) {
    const std::size_t space = failure.find(' ');
    throw RunError(failure.substr(space + 1), std::stoi(failure.substr(0, space)));
  }
  return file;
}

// Whether any rank was asked to stop (request_stop): every rank stops at the same step.
bool stop_agreed() { return ranks::any(stop_requested.load()); }

void settle_phase(Engine& engine, const Scene& scene, h5::File* file, const RunOptions& opt, std::ostream& log) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  auto t_shown = t0;
  const SettleReport rep = settle(engine, scene, [&](double t) {
    // The checkpoint holds the poured state, and settling from it is deterministic: a stop here
    // loses nothing but the settling done so far.
    if (stop_agreed())
      throw RunError(opt.output + ": interrupted while settling; continue with --resume", exit_interrupted);
    const auto now = clock::now();
    if (std::chrono::duration<double>(now - t_shown).count() < (opt.progress_on_terminal ? 0.5 : 10.0)) return;
    t_shown = now;
    std::ostringstream line;
    line << "settling: " << std::fixed << std::setprecision(3) << t << " s of at most " << scene.fill.max_settle_time
         << " s";
    log << (opt.progress_on_terminal ? "\r" : "") << line.str() << (opt.progress_on_terminal ? "   " : "\n")
        << std::flush;
  });
  if (opt.progress_on_terminal) log << "\n";
  if (!rep.failure.empty()) throw RunError(opt.output + ": unstable while settling: " + rep.failure, exit_unstable);
  if (file) {
    file->set_attr("/fields", "settle_time", rep.time);
    file->set_attr("/fields", "settle_steps", rep.steps);
    file->set_attr("/fields", "settled", static_cast<std::int64_t>(rep.settled));
  }
  log << "drumseg run: " << (rep.settled ? "settled" : "settle time limit reached") << " after " << rep.time << " s ("
      << rep.steps << " steps, KE " << rep.kinetic_per_grain << " J per grain, "
      << duration_text(std::chrono::duration<double>(clock::now() - t0).count()) << ")\n";
  if (const std::string why = instability(engine, scene, engine.contact_stats().max_overlap, true); !why.empty())
    throw RunError(opt.output + ": unstable while settling: " + why, exit_unstable);
}

// The grains of initial.from, at the file's velocities; counts the scene gives must be the file's.
GrainCounts load_initial_grains(Engine& engine, const Scene& scene, const std::string& scene_path) {
  try {
    load_data_grains(engine, read_data_file(scene.initial.from), scene.initial.from, scene);
  } catch (const DataFileError& e) {
    throw RunError(e.what(), exit_bad_input);
  }
  GrainCounts counts;
  for (const unsigned char s : engine.particles().species) ++(s == small ? counts.small : counts.large);
  const auto& g = scene.grains;
  if (g.n_small > 0 && (g.n_small != counts.small || g.n_large != counts.large))
    throw RunError(scene_path + ": grains.n_small: the scene has " + std::to_string(g.n_small) + " small + " +
                       std::to_string(g.n_large) + " large grains, " + scene.initial.from + " holds " +
                       std::to_string(counts.small) + " + " + std::to_string(counts.large),
                   exit_bad_input);
  if (counts.small + counts.large == 0) throw RunError(scene.initial.from + ": holds no grains", exit_bad_input);
  // Unsettled, the file's state goes on turning from step 0, so its first forces are those of the turning
  // drum (the walls' velocity); one settled first starts, as a filled drum does, from rest.
  if (!scene.initial.settle) engine.set_omega(2 * std::numbers::pi * scene.drum.rotation_rate);
  engine.rebuild();
  engine.compute_forces();
  return counts;
}

// The run file, resumed from its checkpoint or created (with the grains, filled or read, and the
// initial state as the first checkpoint), and settled where the run starts or resumes settling;
// `start_rotation`: rotation starts at step 0.
std::unique_ptr<h5::File> open_run(const RunOptions& opt, const Scene& scene, const Schedule& sched, Engine& engine,
                                   Progress& pr, bool& start_rotation, std::ostream& log) {
  std::unique_ptr<h5::File> file;
  if (opt.resume) {
    read_checkpoint(opt.output, scene, engine, pr, log);
    file = writer_file([&] { return reopen_run_file(opt.output, scene, engine, pr); });
    log << "drumseg run: resuming " << opt.output << (pr.settling ? " while settling" : "") << " at rotation "
        << sched.rotations(engine.step_count()) << " (step " << engine.step_count() << ")\n";
  } else {
    // The data file is read before the run file is created, so a bad file leaves nothing behind.
    const bool from_file = !scene.initial.from.empty();
    const GrainCounts counts = from_file ? load_initial_grains(engine, scene, opt.scene_path) : grain_counts(scene);
    file = writer_file([&] { return create_run_file(opt, scene, engine); });
    if (!from_file) insert_grains(engine, scene);
    if (file) {
      file->set_attr("/fields", "n_small", counts.small);
      file->set_attr("/fields", "n_large", counts.large);
      file->flush();
    }
    // The initial state is the first checkpoint: settling is deterministic, so a run killed
    // while settling resumes by settling again from here.
    pr.settling = !from_file || scene.initial.settle;
    start_rotation = true;
    if (pr.settling && file) write_checkpoint(*file, engine, scene, pr);
    log << "drumseg run: " << counts.small << " small + " << counts.large << " large grains"
        << (from_file ? " from " + scene.initial.from : std::string()) << (pr.settling ? "; settling" : "") << "\n";
  }
  if (pr.settling) {
    settle_phase(engine, scene, file.get(), opt, log);
    start_rotation = true;
  }
  return file;
}

}  // namespace

std::string checkpoint_path(const std::string& run_file) { return run_file + ".ckpt"; }

std::string safe_copy_path(const std::string& run_file) { return run_file + ".safe"; }

void request_stop() { stop_requested = true; }

Restored restore_checkpoint(const std::string& checkpoint_file) {
  const h5::File c = h5::File::open(checkpoint_file, h5::File::Mode::read_only);
  if (c.attr_int("/state", "format") != checkpoint_format)
    throw RunError(checkpoint_file + ": unknown checkpoint format", exit_bad_input);
  Restored r{parse_scene(c.read_string("/state/scene"), {}, checkpoint_file), nullptr};
  r.engine = std::make_unique<Engine>(engine_config(r.scene));
  restore_engine(c, *r.engine);
  r.engine->set_omega(2 * std::numbers::pi * r.scene.drum.rotation_rate);
  return r;
}

RunSummary run(const RunOptions& opt, std::ostream& log_to) {
  using clock = std::chrono::steady_clock;
  // Every rank runs the loop alike (the slab backend's calls are collective); the writer alone logs
  // and writes the run file and the checkpoint.
  std::ostream quiet(nullptr);
  std::ostream& log = ranks::writer() ? log_to : quiet;
  Scene scene;
  try {
    scene = opt.scene_text.empty() ? load_scene(opt.scene_path, opt.overrides)
                                   : parse_scene(opt.scene_text, opt.overrides, opt.scene_path);
  } catch (const SceneError& e) {
    throw RunError(e.what(), exit_bad_input);
  }
  if (scene.drum.rotation_rate == 0)
    throw RunError(opt.scene_path + ": drum.rotation_rate: must be non-zero for a run (intervals are in rotations)",
                   exit_bad_input);
  if (opt.threads > 0)
    omp_set_num_threads(opt.threads);
  else if (ranks::size() > 1 && !std::getenv("OMP_NUM_THREADS"))
    omp_set_num_threads(1);  // the ranks share the cores: one thread each unless told more

  std::unique_ptr<Engine> engine;
  try {
    EngineConfig config = engine_config(scene);
    config.backend = opt.backend;
    if (!ranks::built() && ranks::launched() > 1)
      throw RunError("this drumseg was built without MPI (DRUMSEG_MPI=OFF): it cannot run as the " +
                         std::to_string(ranks::launched()) + " ranks of an MPI launcher, each of which would write " +
                         opt.output,
                     exit_bad_input);
    // Started by an MPI launcher on more than one rank, the run is the slab backend's.
    if (ranks::size() > 1) {
      if (opt.backend == EngineConfig::BackendKind::serial)
        throw RunError("--backend serial runs on one rank, not " + std::to_string(ranks::size()), exit_bad_input);
      config.backend = EngineConfig::BackendKind::slab;
    }
    if (config.backend == EngineConfig::BackendKind::slab) {
      if (!ranks::built())
        throw RunError("--backend slab: this drumseg was built without MPI (DRUMSEG_MPI=OFF)", exit_bad_input);
      ranks::require();
    }
    engine = std::make_unique<Engine>(std::move(config));
  } catch (const std::invalid_argument& e) {
    throw RunError(opt.scene_path + ": " + e.what(), exit_bad_input);
  }
  const ContactTable& table = engine->config().table;
  const double ratio = table.dt / table.dt_limit;
  log << "drumseg run: dt = " << std::setprecision(4) << table.dt << " s = t_c,min x " << scene.time.dt_fraction
      << "; dt / dt_limit = " << ratio << " (pair stability limit " << table.dt_limit << " s)\n";
  if (ratio >= 1 && !scene.time.allow_unstable)
    throw RunError(opt.scene_path + ": time.dt_fraction: dt = " + std::to_string(table.dt) +
                       " s is above the stability limit " + std::to_string(table.dt_limit) +
                       " s; set time.allow_unstable = true to run anyway",
                   exit_bad_input);
  if (scene.contact.tangential == Tangential::explicit_ && table.summary[0].tangential_stiffness > 2)
    log << "drumseg run: tangential = explicit with gamma_t dt / m_t = " << table.summary[0].tangential_stiffness
        << " (> 2): the viscous branch overshoots and the Coulomb cap bounds it (slip chatters)\n";

  const Schedule sched(scene, table.dt);
  const double omega = 2 * std::numbers::pi * scene.drum.rotation_rate;
  Progress pr;
  bool start_rotation = false;  // a new run, or one resumed while settling: rotation starts at step 0
  std::unique_ptr<h5::File> file;
  try {
    file = open_run(opt, scene, sched, *engine, pr, start_rotation, log);
  } catch (const h5::Error& e) {
    throw RunError(e.what(), exit_bad_input);
  }
  engine->set_omega(omega);

  const double dt = table.dt;
  const auto observe_now = [&]() {
    const std::int64_t s = engine->step_count();
    if (!file) return;
    const Observation o = observe(engine->particles(), scene.slice_count(), scene.drum.length,
                                  scene.output.core_fraction, omega);
    append_frame(*file, o, *engine, s * dt, sched.rotations(s));
  };
  const auto label_if_due = [&]() {
    if (!pr.labelled && engine->step_count() >= sched.label) {
      label_grains(engine->particles(), scene.output.label_bins, scene.drum.length);
      pr.labelled = true;
    }
  };
  if (start_rotation) {
    pr.settling = false;
    engine->set_step_count(0);
    label_if_due();
    observe_now();
    ++pr.frames;
    if (file) write_snapshot(*file, pr.snapshots, engine->particles(), 0, 0);
    ++pr.snapshots;
    if (file) write_checkpoint(*file, *engine, scene, pr);
  }

  RunSummary sum;
  sum.grains = static_cast<std::int64_t>(engine->particles().size());
  const std::int64_t first = engine->step_count();
  const std::int64_t rebuilds_before = engine->rebuild_count();
  const double rebuild_wall_before = engine->rebuild_time().wall;
  const auto t_start = clock::now();
  auto t_report = t_start;
  std::string failure;
  while (engine->step_count() < sched.total) {
    // Up to the next sample (every output falls on one), in stretches short enough that a stop
    // request or a progress line waits for no more than a fraction of a second.
    const std::int64_t at = engine->step_count();
    const Engine::Advanced done = engine->advance(
        std::min({sched.sample - at % sched.sample, sched.total - at, stretch_steps}), scene.time.max_overlap);
    const std::int64_t s = engine->step_count();
    const bool sample = s % sched.sample == 0;
    if (std::string why = instability(*engine, scene, done.max_overlap, sample); !why.empty()) {
      failure = std::move(why);
      break;
    }
    label_if_due();
    if (sample) {
      observe_now();
      ++pr.frames;
    }
    if (s % sched.snapshot == 0) {
      if (file) write_snapshot(*file, pr.snapshots, engine->particles(), s * dt, sched.rotations(s));
      ++pr.snapshots;
    }
    const bool stopping = stop_agreed();
    if (file && (s % sched.checkpoint == 0 || s == sched.total || stopping)) write_checkpoint(*file, *engine, scene, pr);
    const auto now = clock::now();
    const double since = std::chrono::duration<double>(now - t_report).count();
    if (since > (opt.progress_on_terminal ? 0.5 : 10.0) || s == sched.total) {
      t_report = now;
      const double wall = std::chrono::duration<double>(now - t_start).count();
      const double done = static_cast<double>(s - first);
      const double rate = done * sum.grains / std::max(wall, 1e-9);
      const double eta = (sched.total - s) * wall / std::max(done, 1.0);
      std::ostringstream line;
      line << "rotation " << std::fixed << std::setprecision(2) << sched.rotations(s) << " / "
           << sched.rotations(sched.total) << "  " << std::scientific << std::setprecision(2) << rate
           << " p-steps/s  ETA " << duration_text(eta);
      if (opt.progress_on_terminal)
        log << "\r" << line.str() << "   " << std::flush;
      else
        log << line.str() << "\n";
    }
    if (stopping) break;
  }
  if (opt.progress_on_terminal) log << "\n";
#if DRUMSEG_HAVE_MPI
  if (const auto* slabs = dynamic_cast<const SlabBackend*>(&engine->backend())) {
    const SlabBackend::Traffic t = slabs->traffic();
    const int n = slabs->ranks();
    const auto per = [&](double bytes, std::int64_t times) { return bytes / n / std::max<std::int64_t>(times, 1) / 1e3; };
    log << "drumseg run: slab backend: " << n << (n == 1 ? " rank, " : " ranks, ") << slabs->crossed()
        << " grains crossed a face, " << slabs->wrapped() << " of them the periodic ends; sent per rank: "
        << per(t.step_bytes, t.steps) << " kB a step, " << per(t.rebuild_bytes, t.rebuilds) << " kB a rebuild, "
        << per(t.gather_bytes, t.gathers) << " kB a gather (" << t.steps << " steps, " << t.rebuilds << " rebuilds, "
        << t.gathers << " gathers)\n";
  }
#endif
  sum.steps = engine->step_count() - first;
  sum.wall_seconds = std::chrono::duration<double>(clock::now() - t_start).count();
  sum.particle_steps_per_second = sum.steps * static_cast<double>(sum.grains) / std::max(sum.wall_seconds, 1e-9);
  sum.rotations = sched.rotations(engine->step_count());
  sum.pairs_per_grain = static_cast<double>(engine->pair_count()) / std::max<std::int64_t>(1, sum.grains);
  sum.contacts_per_grain =
      static_cast<double>(engine->contact_stats().contacts) / std::max<std::int64_t>(1, sum.grains);
  sum.rebuild_share = (engine->rebuild_time().wall - rebuild_wall_before) / std::max(sum.wall_seconds, 1e-9);
  sum.steps_per_rebuild =
      static_cast<double>(sum.steps) / std::max<std::int64_t>(1, engine->rebuild_count() - rebuilds_before);
  if (file) {
    file->flush();
    file->close();
  }
  if (!failure.empty())
    throw RunError(opt.output + ": unstable at rotation " + std::to_string(sched.rotations(engine->step_count())) +
                       " (step " + std::to_string(engine->step_count()) + "): " + failure +
                       "; the last good checkpoint is " + checkpoint_path(opt.output),
                   exit_unstable);
  if (engine->step_count() < sched.total)
    throw RunError(opt.output + ": interrupted at rotation " + std::to_string(sum.rotations) +
                       "; continue with --resume",
                   exit_interrupted);
  return sum;
}

}  // namespace drumseg::dem
