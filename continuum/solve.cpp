#include "continuum/solve.hpp"

#include "continuum/bands.hpp"
#include "continuum/integrate.hpp"
#include "fields/h5.hpp"
#include "fields/metrics.hpp"

#include <sys/utsname.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iomanip>

namespace drumseg::continuum {

namespace h5 = fields::h5;

namespace {

std::string now_iso() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string machine() {
  utsname u{};
  if (uname(&u) != 0) return "unknown";
  return std::string(u.nodename) + " " + u.sysname + " " + u.release + " " + u.machine;
}

void write_scene(h5::File& f, const ModelFile& file) {
  f.write_string("/scene/toml", file.canonical_toml());
  f.write_string("/scene/source", file.source_text);
  for (const auto& [key, value] : file.keys()) {
    if (const double* v = std::get_if<double>(&value)) f.set_attr("/scene", key, *v);
    else f.set_attr("/scene", key, std::get<std::string>(value));
  }
  f.set_attr("/scene", "program_version", std::string(DRUMSEG_VERSION));
  f.set_attr("/scene", "git_commit", std::string(DRUMSEG_GIT_COMMIT));
  f.set_attr("/scene", "date", now_iso());
  f.set_attr("/scene", "threads", std::int64_t{1});
  f.set_attr("/scene", "machine", machine());
}

const char* const kSeries[] = {"time", "rotations", "delta_seg", "delta_left", "delta_right", "band_count", "mass"};

void create_layout(h5::File& f, const ModelFile& file, const Model& model) {
  std::vector<double> z(file.grid.cells);
  for (int i = 0; i < file.grid.cells; ++i) z[i] = file.grid.centre(i);
  f.write("/fields/z", z);
  f.set_attr("/fields/z", "unit", std::string("m"));
  f.create_appendable<double>("/fields/t", 1);
  f.set_attr("/fields/t", "unit", std::string("s (rotations / drum.rotation_rate)"));
  f.create_appendable<double>("/fields/rotations", 1);
  f.set_attr("/fields/rotations", "unit", std::string("drum rotations (the model's time unit)"));
  for (const OutputField& o : model.output_fields()) {
    f.create_appendable<double>("/fields/" + o.name, static_cast<hsize_t>(file.grid.cells));
    f.set_attr("/fields/" + o.name, "unit", o.unit);
  }
  for (const char* s : kSeries) f.create_appendable<double>(std::string("/series/") + s, 1);
  f.set_attr("/series/time", "unit", std::string("s"));
  f.set_attr("/series/mass", "unit", std::string("m (integral of c_small dz)"));
  f.set_attr("/fields", "model", std::string(model.name()));
}

class Progress {
public:
  Progress(std::ostream& out, bool on, double end) : out_(out), on_(on), end_(end) {}
  void at(double t) {
    if (!on_) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = t > 0 ? elapsed * (end_ - t) / t : 0.0;
    out_ << "\rdrumseg solve: " << std::fixed << std::setprecision(1) << t << " / " << end_ << " rotations ("
         << std::setprecision(0) << 100 * t / end_ << " %), ETA " << eta << " s   " << std::flush;
    out_.unsetf(std::ios::floatfield);
    if (t >= end_) out_ << "\n";
  }

private:
  std::ostream& out_;
  bool on_;
  double end_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

SolveSummary solve_model_file(const SolveOptions& opt, std::ostream& progress) {
  const ModelFile file = read_model_file(opt.model_path, opt.overrides);
  std::unique_ptr<Model> model = file.make_model();
  if (std::filesystem::exists(opt.output) && !opt.overwrite)
    throw ModelFileError(opt.output + ": exists (pass --overwrite to replace it)");

  const std::string tmp = opt.output + ".tmp";
  h5::File out = h5::File::create(tmp);
  write_scene(out, file);
  create_layout(out, file, *model);

  SolveSummary sum;
  sum.model = file.model;
  sum.method = method_name(file.solver.method);
  sum.cells = file.grid.cells;
  const double dz = file.grid.dz();
  const double contrast = kBandContrast * model->parameter_values()[kPhiAmp];
  const auto fields = model->output_fields();
  std::vector<double> row(file.grid.cells), c(file.grid.cells);
  double mass0 = 0;
  Progress pr(progress, opt.progress_on_terminal, file.rotations);

  auto frame = [&](double t, const std::vector<double>& y) {
    const double seconds = t / file.rotation_rate;
    out.append_row("/fields/t", &seconds, 1);
    out.append_row("/fields/rotations", &t, 1);
    model->output_field(0, t, y.data(), c.data());
    out.append_row("/fields/c_small", c);
    for (std::size_t k = 1; k < fields.size(); ++k) {
      model->output_field(static_cast<int>(k), t, y.data(), row.data());
      out.append_row("/fields/" + fields[k].name, row);
    }
    double mass = 0;
    for (double v : c) mass += v * dz;
    if (sum.frames == 0) mass0 = mass;
    sum.mass_drift = std::max(sum.mass_drift, std::abs(mass - mass0) / std::abs(mass0));
    const fields::Segregation seg = fields::segregation(c);
    sum.band_count_final = band_count(c, contrast);
    sum.delta_seg_final = seg.total;
    const double series[] = {seconds, t, seg.total, seg.left, seg.right, static_cast<double>(sum.band_count_final), mass};
    for (std::size_t k = 0; k < std::size(kSeries); ++k) out.append_row(std::string("/series/") + kSeries[k], &series[k], 1);
    out.flush();
    ++sum.frames;
    pr.at(t);
  };

  const auto start = std::chrono::steady_clock::now();
  try {
    sum.statistics = integrate(*model, initial_state(file, *model), 0.0, file.output_times(), file.solver, frame);
  } catch (...) {
    out.close();
    std::filesystem::remove(tmp);
    throw;
  }
  sum.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.set_attr("/fields", "steps", static_cast<std::int64_t>(sum.statistics.steps));
  out.set_attr("/fields", "rhs_evaluations", static_cast<std::int64_t>(sum.statistics.rhs_evaluations));
  out.set_attr("/fields", "mass_drift", sum.mass_drift);
  out.close();
  std::filesystem::rename(tmp, opt.output);
  return sum;
}

fields::SpaceTimeField solve_small_fraction(const ModelFile& file) {
  auto m = file.make_model();
  const Trajectory tr = solve(*m, initial_state(file, *m), 0.0, file.output_times(), file.solver);
  fields::SpaceTimeField c;
  c.length = file.grid.length;
  for (int i = 0; i < file.grid.cells; ++i) c.z.push_back(file.grid.centre(i));
  std::vector<double> row(file.grid.cells);
  for (std::size_t k = 0; k < tr.times.size(); ++k) {
    m->output_field(0, tr.times[k], tr.y[k].data(), row.data());
    c.rotations.push_back(tr.times[k]);
    c.values.insert(c.values.end(), row.begin(), row.end());
  }
  return c;
}

}  // namespace drumseg::continuum
