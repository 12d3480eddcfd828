#include "coupling/predict.hpp"

#include "continuum/registry.hpp"
#include "fields/band_history.hpp"
#include "fields/segregation_series.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace drumseg::coupling {

namespace h5 = fields::h5;

namespace {

std::string group(const std::string& model) { return "/predictions/" + model; }

std::unique_ptr<continuum::Model> rebuild(const FitRecord& fit) {
  if (fit.cells <= 0 || !(fit.length > 0))
    throw std::invalid_argument("fit of " + fit.model + ": no grid (cells " + std::to_string(fit.cells) + ")");
  std::unique_ptr<continuum::Model> m = continuum::make_model(fit.model, {fit.cells, fit.length});
  for (const auto& [name, value] : fit.parameters) m->set_parameter(name, value);
  if (fit.end_state.size() != static_cast<std::size_t>(m->size()))
    throw std::invalid_argument("fit of " + fit.model + ": end_state has " + std::to_string(fit.end_state.size()) +
                                " values, the model needs " + std::to_string(m->size()));
  return m;
}

}  // namespace

std::vector<double> prediction_times(const PredictionSchedule& s) {
  if (!(s.until > s.start))
    throw std::invalid_argument("--until " + std::to_string(s.until) + " is not after the data's end at rotation " +
                                std::to_string(s.start));
  if (!(s.step > 0) || s.uniform_frames < 1 || s.geometric_frames < 0)
    throw std::invalid_argument("prediction: frame spacing and counts must be positive");
  std::vector<double> t;
  for (int k = 1; k < s.uniform_frames; ++k) {
    const double v = s.start + k * s.step;
    if (v >= s.until) break;
    t.push_back(v);
  }
  const double from = t.empty() ? s.start : t.back();
  if (s.geometric_frames > 0 && from > 0) {
    // Geometric from the end of the uniform stretch; a factor below 1 + step/from would crowd
    // frames closer than the data's spacing, so the count is cut to what the span allows.
    const double ratio = std::pow(s.until / from, 1.0 / s.geometric_frames);
    const double minimum = 1 + s.step / from;
    const int frames = ratio >= minimum ? s.geometric_frames
                                        : std::max(1, static_cast<int>(std::log(s.until / from) / std::log(minimum)));
    const double r = std::pow(s.until / from, 1.0 / frames);
    for (int k = 1; k < frames; ++k) t.push_back(from * std::pow(r, k));
  } else {
    for (double v = from + s.step; v < s.until; v += s.step) t.push_back(v);
  }
  t.push_back(s.until);
  return t;
}

Prediction predict(const FitRecord& fit, const std::vector<double>& times, double mixed_small_fraction,
                   const continuum::SolverSettings& solver, const PredictProgress& progress) {
  std::unique_ptr<continuum::Model> model = rebuild(fit);
  const double t0 = fit.end_state_rotations;
  if (times.empty() || !(times.front() > t0))
    throw std::invalid_argument("prediction of " + fit.model + ": output times must start after rotation " +
                                std::to_string(t0));
  Prediction p;
  p.model = fit.model;
  p.start_rotations = t0;
  p.until_rotations = times.back();
  const int cells = fit.cells;
  const auto outputs = model->output_fields();
  fields::SpaceTimeField& c = p.fields.small;
  c.length = fit.length;
  for (int i = 0; i < cells; ++i) c.z.push_back(model->grid().centre(i));
  std::optional<std::size_t> core_index;
  for (std::size_t k = 1; k < outputs.size(); ++k) {
    p.other_fields.push_back({outputs[k].name, {}});
    if (outputs[k].name == "core_small") core_index = k - 1;
  }
  std::vector<double> row(cells);
  const std::size_t frames = times.size() + 1;
  const auto frame = [&](double t, const std::vector<double>& y) {
    c.rotations.push_back(t);
    model->output_field(0, t, y.data(), row.data());
    c.values.insert(c.values.end(), row.begin(), row.end());
    for (std::size_t k = 1; k < outputs.size(); ++k) {
      model->output_field(static_cast<int>(k), t, y.data(), row.data());
      auto& v = p.other_fields[k - 1].second;
      v.insert(v.end(), row.begin(), row.end());
    }
    if (progress) progress(c.rotations.size(), frames, t);
  };
  const auto start = std::chrono::steady_clock::now();
  p.statistics = continuum::integrate(*model, fit.end_state, t0, times, solver, frame);
  p.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // Uniform leading frames: those whose spacing equals the first one's (to round-off).
  p.uniform_frames = std::min<std::size_t>(2, c.n_t());
  if (c.n_t() >= 2) {
    p.uniform_step = c.rotations[1] - c.rotations[0];
    while (p.uniform_frames < c.n_t() &&
           std::abs(c.rotations[p.uniform_frames] - c.rotations[p.uniform_frames - 1] - p.uniform_step) <=
               1e-9 * std::max(1.0, c.rotations[p.uniform_frames]))
      ++p.uniform_frames;
  }
  if (core_index) {
    fields::SpaceTimeField core = c;
    core.values = p.other_fields[*core_index].second;
    p.fields.core = std::move(core);
  }
  p.fields.mixed_small_fraction = mixed_small_fraction;

  // The same band detection and arrest as every run's analysis (docs/analysis.md).
  const fields::BandOptions bands_options;
  const auto bands = fields::detect_band_frames(c, bands_options);
  const auto seg = fields::segregation_series(c);
  p.coarsening = fields::coarsening(bands, c.rotations, seg.total);
  p.band_count = p.coarsening.count;
  std::vector<double> n(p.band_count.begin(), p.band_count.end());
  std::vector<double> t = c.rotations;
  // The start frame is the data's; the law describes what the model adds after it.
  t.erase(t.begin());
  n.erase(n.begin());
  if (t.size() >= min_law_samples) {
    p.laws = compare_coarsening_laws(t, n);
    p.law = p.laws.best();
  }
  return p;
}

void write_prediction(h5::File& run, const Prediction& p, double seconds_per_rotation) {
  const std::string g = group(p.model);
  run.remove(g);
  run.create_group(g);
  const fields::SpaceTimeField& c = p.fields.small;
  const auto frames = static_cast<hsize_t>(c.n_t()), cells = static_cast<hsize_t>(c.n_z());
  run.write(g + "/z", c.z);
  run.set_attr(g + "/z", "unit", std::string("m"));
  run.write(g + "/rotations", c.rotations);
  std::vector<double> seconds;
  for (double r : c.rotations) seconds.push_back(r * seconds_per_rotation);
  run.write(g + "/t", seconds);
  run.set_attr(g + "/t", "unit", std::string("s"));
  run.write(g + "/c_small", c.values, {frames, cells});
  for (const auto& [name, values] : p.other_fields) run.write(g + "/" + name, values, {frames, cells});
  run.write(g + "/band_count", p.band_count);
  run.set_attr(g, "model", p.model);
  run.set_attr(g, "length", c.length);
  run.set_attr(g, "mixed_small_fraction", p.fields.mixed_small_fraction);
  run.set_attr(g, "start_rotations", p.start_rotations);
  run.set_attr(g, "until_rotations", p.until_rotations);
  run.set_attr(g, "uniform_frames", static_cast<std::int64_t>(p.uniform_frames));
  run.set_attr(g, "uniform_step", p.uniform_step);
  run.set_attr(g, "forecast", static_cast<std::int64_t>(p.forecast));
  if (!p.forecast) run.set_attr(g, "caveat", "not a forecast: " + p.caveat);
  run.set_attr(g, "law", std::string(law_name(p.law.kind)));
  run.set_attr(g, "law_formula", p.law.formula());
  run.set_attr(g, "law_a", p.law.a);
  run.set_attr(g, "law_b", p.law.b);
  run.set_attr(g, "law_rms", p.law.rms);
  run.set_attr(g, "law_r_squared", p.law.r_squared);
  // Whether the data single out the law (docs/analysis.md, "Coarsening laws"), and its intervals.
  run.set_attr(g, "law_decided", static_cast<std::int64_t>(p.laws.decided));
  if (p.laws.fits.size() > 1) {
    run.set_attr(g, "law_runner_up", std::string(law_name(p.laws.fits[1].kind)));
    run.set_attr(g, "law_runner_up_delta_aicc", p.laws.delta(1));
  }
  run.set_attr(g, "law_converged", static_cast<std::int64_t>(p.law.converged));
  run.set_attr(g, "law_a_low", p.law.a_interval.low);
  run.set_attr(g, "law_a_high", p.law.a_interval.high);
  run.set_attr(g, "law_b_low", p.law.b_interval.low);
  run.set_attr(g, "law_b_high", p.law.b_interval.high);
  run.set_attr(g, "arrest_rotations", p.coarsening.arrest_rotations);
  run.set_attr(g, "arrested", static_cast<std::int64_t>(p.coarsening.arrested));
  run.set_attr(g, "last_change_rotations", p.coarsening.last_change_rotations);
  run.set_attr(g, "plateau_start_rotations", p.coarsening.plateau_start_rotations);
  run.set_attr(g, "final_band_count", static_cast<std::int64_t>(p.band_count.empty() ? 0 : p.band_count.back()));
  run.set_attr(g, "steps", static_cast<std::int64_t>(p.statistics.steps));
  run.set_attr(g, "wall_seconds", p.wall_seconds);
}

std::vector<std::string> predicted_models(const h5::File& run) {
  return run.exists("/predictions") ? run.children("/predictions") : std::vector<std::string>{};
}

fields::RunFields read_prediction_fields(const h5::File& run, const std::string& model, std::size_t* uniform_frames) {
  const std::string g = group(model);
  if (!run.exists(g)) throw std::invalid_argument(run.path() + ": no prediction of " + model + " (run drumseg predict first)");
  fields::RunFields f;
  f.small.z = run.read<double>(g + "/z");
  f.small.rotations = run.read<double>(g + "/rotations");
  f.small.length = run.attr_double(g, "length");
  f.small.values = run.read<double>(g + "/c_small");
  f.small.check((g + "/c_small").c_str());
  if (run.exists(g + "/core_small")) {
    fields::SpaceTimeField core = f.small;
    core.values = run.read<double>(g + "/core_small");
    core.check((g + "/core_small").c_str());
    f.core = std::move(core);
  }
  f.mixed_small_fraction = run.attr_double(g, "mixed_small_fraction");
  if (uniform_frames) *uniform_frames = static_cast<std::size_t>(run.attr_int(g, "uniform_frames"));
  return f;
}

Prediction predict_run(const PredictRunOptions& o, const PredictProgress& progress) {
  if (o.band.draws == 1) throw std::invalid_argument("--draws 1: a band needs at least 2 draws (0: none)");
  if (!o.against.empty() && o.band.draws == 0) throw std::invalid_argument("--against needs a band (--draws N)");
  h5::File run = h5::File::open(o.run, h5::File::Mode::read_write);
  const auto rotations = run.read<double>("/fields/rotations");
  if (rotations.size() < 2) throw std::invalid_argument(o.run + ": fewer than 2 frames in /fields");
  const double data_end = rotations.back();
  if (!(o.until > data_end))
    throw std::invalid_argument("--until " + std::to_string(o.until) + " is not after the data's end at rotation " +
                                std::to_string(data_end));
  const FitRecord fit = read_fit(run, o.model);
  if (o.band.draws > 0) require_band_record(fit);
  const std::string why = fit.undetermined_reason();
  if (!why.empty() && !o.force)
    throw PredictionRefused("no forecast from /fits/" + o.model + ": " + why + " (--force integrates it anyway, labelled not a forecast)");
  PredictionSchedule s;
  s.start = fit.end_state_rotations;
  s.step = rotations[rotations.size() - 1] - rotations[rotations.size() - 2];
  s.until = o.until;
  s.uniform_frames = o.uniform_frames;
  s.geometric_frames = o.geometric_frames;
  const fields::RunFields data = fields::read_run_fields(run);
  Prediction p = predict(fit, prediction_times(s), data.mixed_small_fraction, {}, progress);
  p.forecast = why.empty();
  p.caveat = why;
  // Seconds per rotation from the scene, or from the run's own clock.
  double spr = 0;
  if (run.has_attr("/scene", "drum.rotation_rate")) spr = 1 / run.attr_double("/scene", "drum.rotation_rate");
  else if (run.exists("/fields/t")) spr = run.read<double>("/fields/t").back() / data_end;
  write_prediction(run, p, spr);
  if (o.band.draws > 0) {
    std::vector<double> beyond;
    for (std::size_t j = 0; j < p.fields.small.n_t(); ++j)
      if (p.fields.small.rotations[j] > data_end) beyond.push_back(p.fields.small.rotations[j]);
    p.band = prediction_band(fit, read_observations(run), data, beyond, o.band);
    p.coverage = band_coverage(*p.band, data);
    write_band(run, o.model, *p.band, *p.coverage);
    for (const std::string& other : o.against) {
      try {
        p.against.emplace_back(other, band_coverage(*p.band, fields::read_run_fields(h5::File::open(other, h5::File::Mode::read_only))));
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("--against " + other + ": " + e.what());
      }
    }
  }
  run.close();
  return p;
}

}  // namespace drumseg::coupling
