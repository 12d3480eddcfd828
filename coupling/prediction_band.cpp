#include "coupling/prediction_band.hpp"

#include "continuum/integrate.hpp"
#include "continuum/registry.hpp"
#include "coupling/compare.hpp"
#include "coupling/fit.hpp"
#include "fields/band_history.hpp"
#include "fields/counting_noise.hpp"
#include "fields/noise_floor.hpp"
#include "fields/segregation_series.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace drumseg::coupling {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// What the DEM's analysis sees of a field: per frame N and Delta_seg, and the first merging after
// `after` (rotations).
struct Seen {
  std::vector<int> count;
  std::vector<double> delta;
  FirstMerging merging{std::nan(""), std::nan("")};
};

Seen analyse(const fields::RunFields& f, double after) {
  const CompareOptions options;
  Seen s;
  const auto bands = fields::band_frames(f, options.oscillation.bands);
  const auto history = fields::follow_bands(bands, f.small.rotations);
  s.delta = fields::segregation_series(f.small).total;
  s.count = fields::coarsening(bands, f.small.rotations, s.delta, options.coarsening).count;
  for (const fields::BandEvent& e : history.events)
    if (e.type == fields::EventType::merging && e.rotations > after) {
      s.merging = {e.rotations, e.position};
      break;
    }
  return s;
}

// The order statistics bracketing the central `level` of sorted values (nearest ranks outward).
double lower_rank(const std::vector<double>& sorted, double level) {
  const double q = (1 - level) / 2 * static_cast<double>(sorted.size() - 1);
  return sorted[static_cast<std::size_t>(std::floor(q))];
}
double upper_rank(const std::vector<double>& sorted, double level) {
  const double q = (1 + level) / 2 * static_cast<double>(sorted.size() - 1);
  return sorted[static_cast<std::size_t>(std::ceil(q))];
}
double median_rank(const std::vector<double>& sorted) { return sorted[(sorted.size() - 1) / 2]; }

// c over the run's frames and beyond with the observation's noise: the counting noise where the run
// has counts (AR(1) over the run's frames, independent beyond), else white at the run's level.
fields::SpaceTimeField observed(const fields::SpaceTimeField& c, std::size_t run_frames, bool counts,
                                fields::CountingNoise noise, double level, std::uint64_t seed) {
  if (!counts) {
    fields::SpaceTimeField out = c;
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal;
    for (double& v : out.values) v = std::clamp(v, 0.0, 1.0) + noise.scale * level * normal(rng);
    return out;
  }
  const double end = c.rotations[run_frames - 1];
  noise.seed = seed;
  fields::SpaceTimeField out = fields::with_counting_noise(fields::frames_between(c, c.rotations.front(), end), noise);
  if (run_frames < c.n_t()) {
    noise.rho = 0;
    noise.seed = seed + 1;
    const fields::SpaceTimeField later = fields::with_counting_noise(fields::frames_between(c, c.rotations[run_frames], c.rotations.back()), noise);
    out.rotations.insert(out.rotations.end(), later.rotations.begin(), later.rotations.end());
    out.values.insert(out.values.end(), later.values.begin(), later.values.end());
  }
  return out;
}

std::size_t nearest_frame(const std::vector<double>& rotations, double t) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < rotations.size(); ++i)
    if (std::abs(rotations[i] - t) < std::abs(rotations[best] - t)) best = i;
  return best;
}

}  // namespace

void require_band_record(const FitRecord& fit) {
  const std::size_t k = fit.fitted.size(), nx = k + static_cast<std::size_t>(std::max(fit.cells, 0));
  if (fit.x_estimate.size() != nx || fit.x_covariance.size() != nx * nx || fit.fitted_scales.size() != k)
    throw std::invalid_argument("fit of " + fit.model +
                                ": no joint covariance of its parameters and start state (fit it again to draw a prediction band)");
}

PredictionBand prediction_band(const FitRecord& fit, const Observations& obs, const fields::RunFields& data,
                               const std::vector<double>& beyond, const BandSettings& settings) {
  if (settings.draws < 2) throw std::invalid_argument("--draws " + std::to_string(settings.draws) + ": at least 2");
  if (!(settings.level > 0 && settings.level < 1))
    throw std::invalid_argument("--level " + std::to_string(settings.level) + ": must lie in (0, 1)");
  require_band_record(fit);
  const std::size_t k = fit.fitted.size(), cells = static_cast<std::size_t>(fit.cells), nx = k + cells;
  if (static_cast<int>(cells) != obs.cells || data.small.n_z() != cells)
    throw std::invalid_argument("fit of " + fit.model + ": its grid has " + std::to_string(cells) + " cells, the run " +
                                std::to_string(data.small.n_z()) + " slices");
  std::vector<FittedParameter> fitted;
  for (std::size_t a = 0; a < k; ++a) fitted.push_back({fit.fitted[a], scale_from_name(fit.fitted_scales[a])});

  PredictionBand band;
  band.level = settings.level;
  band.after_rotations = fit.holdout_to_rotations;
  band.cells = cells;
  const double t0 = fit.from_rotations;
  const std::vector<double>& run_rotations = data.small.rotations;
  const std::size_t first = nearest_frame(run_rotations, t0);
  band.rotations.assign(run_rotations.begin() + static_cast<std::ptrdiff_t>(first), run_rotations.end());
  band.run_frames = band.rotations.size();
  for (double t : beyond)
    if (t > band.rotations.back()) band.rotations.push_back(t);
  const std::size_t frames = band.rotations.size();
  const std::vector<double> times(band.rotations.begin() + 1, band.rotations.end());

  // x = x-hat + V sqrt(L) z: the covariance's eigenvectors, a direction of negative round-off
  // eigenvalue taken as flat.
  Eigen::MatrixXd cov(static_cast<Eigen::Index>(nx), static_cast<Eigen::Index>(nx));
  for (std::size_t r = 0; r < nx; ++r)
    for (std::size_t c = 0; c < nx; ++c)
      cov(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = fit.x_covariance[r * nx + c];
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(cov);
  const Eigen::MatrixXd root = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  const Eigen::Map<const Eigen::VectorXd> x_hat(fit.x_estimate.data(), static_cast<Eigen::Index>(nx));

  // The noise (fields/counting_noise.hpp): each slice's mean solid volume over the run, in small-grain
  // volumes, AR(1) along the run's frames as the fit whitened them, independent beyond them.
  const bool counts = !obs.small.volume.empty() && obs.small.volume_ratio > 0;
  fields::CountingNoise noise;
  if (counts) {
    noise.volumes.assign(cells, 0.0);
    std::vector<int> n(cells, 0);
    for (std::size_t e = 0; e < obs.small.volume.size(); ++e)
      if (obs.small.volume[e] > 0) noise.volumes[e % cells] += obs.small.volume[e], ++n[e % cells];
    for (std::size_t i = 0; i < cells; ++i) noise.volumes[i] = n[i] ? noise.volumes[i] / n[i] : 0;
    noise.volume_ratio = obs.small.volume_ratio;
  }
  noise.rho = std::clamp(fit.frame_correlation, 0.0, kMaxCorrelation);
  noise.rho_step = band.run_frames > 1 ? band.rotations[1] - band.rotations[0] : 1;
  noise.scale = std::isfinite(fit.noise_scale) && fit.noise_scale > 0 ? fit.noise_scale : 1.0;

  std::mt19937_64 rng(settings.seed);
  std::normal_distribution<double> normal;
  continuum::SolverSettings solver;
  solver.max_steps = 20000;  // as in the fit: a draw that stiffens beyond this fails, counted
  std::vector<std::vector<double>> count(frames), delta(frames);
  std::vector<double> x(nx), row(cells);
  Eigen::VectorXd z(static_cast<Eigen::Index>(nx));
  for (int d = 0; d < settings.draws; ++d) {
    std::vector<double> p(k);
    for (int tries = 0;; ++tries) {
      for (Eigen::Index i = 0; i < z.size(); ++i) z(i) = normal(rng);
      const Eigen::VectorXd xd = x_hat + root * z;
      for (std::size_t i = 0; i < nx; ++i) x[i] = xd(static_cast<Eigen::Index>(i));
      bool inside = true;
      for (std::size_t a = 0; a < k && inside; ++a) {
        try {
          p[a] = fitted[a].from_x(x[a]);
        } catch (const std::domain_error&) {
          inside = false;
        }
      }
      if (inside) break;
      ++band.redrawn;
      if (tries == 1000) throw std::invalid_argument("fit of " + fit.model + ": its covariance puts almost no draw inside the parameters' domain");
    }
    std::unique_ptr<continuum::Model> model = continuum::make_model(fit.model, {fit.cells, fit.length});
    for (const auto& [name, value] : fit.parameters) model->set_parameter(name, value);
    for (std::size_t a = 0; a < k; ++a) model->set_parameter(fitted[a].name, p[a]);
    std::vector<double> y0(static_cast<std::size_t>(model->size()));
    model->state_from_profile(std::span<const double>(x).subspan(k), y0);

    fields::SpaceTimeField c;
    c.z = data.small.z;
    c.length = data.small.length;
    const auto frame = [&](double t, const std::vector<double>& y) {
      model->output_field(0, t, y.data(), row.data());
      c.rotations.push_back(t);
      c.values.insert(c.values.end(), row.begin(), row.end());
    };
    try {
      continuum::integrate(*model, y0, t0, times, solver, frame);
    } catch (const continuum::SolveError&) {
      ++band.failed;
      continue;
    }
    if (c.n_t() != frames) throw std::logic_error("prediction band: a draw gave the wrong number of frames");
    fields::RunFields f;
    f.small = observed(c, band.run_frames, counts, noise, obs.small.noise, rng());
    f.mixed_small_fraction = data.mixed_small_fraction;
    if (counts) {
      // As a DEM run records them: small and large counts of each slice's solid volume.
      fields::SpaceTimeField large = f.small;
      for (std::size_t e = 0; e < f.small.values.size(); ++e) {
        const double v = noise.volumes[e % cells], cn = std::clamp(f.small.values[e], 0.0, 1.0);
        f.small.values[e] = std::round(cn * v);
        large.values[e] = std::round((1 - cn) * v / noise.volume_ratio);
      }
      f.noise = fields::mixture_noise(f.small, large, 1, noise.volume_ratio);
    }
    const Seen s = analyse(f, band.after_rotations);
    for (std::size_t j = 0; j < frames; ++j) {
      count[j].push_back(s.count[j]);
      delta[j].push_back(s.delta[j]);
    }
    band.mergings.push_back(s.merging);
  }
  band.draws = static_cast<int>(band.mergings.size());
  if (band.draws < 2) throw std::invalid_argument("fit of " + fit.model + ": fewer than 2 draws could be integrated");
  for (std::size_t j = 0; j < frames; ++j) {
    std::sort(count[j].begin(), count[j].end());
    std::sort(delta[j].begin(), delta[j].end());
    band.count_low.push_back(lower_rank(count[j], band.level));
    band.count_median.push_back(median_rank(count[j]));
    band.count_high.push_back(upper_rank(count[j], band.level));
    band.delta_low.push_back(lower_rank(delta[j], band.level));
    band.delta_median.push_back(median_rank(delta[j]));
    band.delta_high.push_back(upper_rank(delta[j], band.level));
  }
  std::vector<double> when;
  int merged = 0, left = 0;
  for (const FirstMerging& m : band.mergings) {
    const bool some = !std::isnan(m.rotations);
    when.push_back(some ? m.rotations : kInf);
    merged += some;
    left += some && m.position < fit.length / 2;
  }
  std::sort(when.begin(), when.end());
  band.merging_low = lower_rank(when, band.level);
  band.merging_median = median_rank(when);
  band.merging_high = upper_rank(when, band.level);
  band.merging_fraction = static_cast<double>(merged) / band.draws;
  band.left_fraction = merged ? static_cast<double>(left) / merged : std::nan("");
  return band;
}

BandCoverage band_coverage(const PredictionBand& band, const fields::RunFields& data) {
  BandCoverage c;
  if (data.small.n_z() != band.cells)
    throw std::invalid_argument("it has " + std::to_string(data.small.n_z()) + " slices, the fitted run " + std::to_string(band.cells));
  const Seen s = analyse(data, band.after_rotations);
  const std::size_t first = nearest_frame(data.small.rotations, band.rotations.front());
  for (std::size_t j = 0; j < band.run_frames && first + j < data.small.n_t(); ++j) {
    if (!(band.rotations[j] > band.after_rotations)) continue;
    const std::size_t f = first + j;
    // Another run (another seed of the scene) is compared frame by frame: its frames must be these.
    if (std::abs(data.small.rotations[f] - band.rotations[j]) > 1e-6 * std::max(1.0, band.rotations[j]))
      throw std::invalid_argument("its frames are not the fitted run's (rotation " + std::to_string(data.small.rotations[f]) +
                                  " against " + std::to_string(band.rotations[j]) + ")");
    ++c.frames;
    c.count_inside += s.count[f] >= band.count_low[j] && s.count[f] <= band.count_high[j];
    c.delta_inside += s.delta[f] >= band.delta_low[j] && s.delta[f] <= band.delta_high[j];
  }
  c.merging = s.merging;
  const double t = std::isnan(s.merging.rotations) ? kInf : s.merging.rotations;
  // A DEM without a merging by its end is covered when the band allows none by then.
  const double end = data.small.rotations.back();
  c.merging_covered = std::isinf(t) ? !(band.merging_high <= end) : t >= band.merging_low && t <= band.merging_high;
  if (!std::isinf(t) && !std::isnan(band.left_fraction)) {
    const bool dem_left = s.merging.position < data.small.length / 2;
    c.side_agrees = dem_left == (band.left_fraction > 0.5);
  }
  return c;
}

void write_band(fields::h5::File& run, const std::string& model, const PredictionBand& band, const BandCoverage& coverage) {
  const std::string g = "/predictions/" + model + "/band";
  run.remove(g);
  run.create_group(g);
  run.write(g + "/rotations", band.rotations);
  run.write(g + "/count_low", band.count_low);
  run.write(g + "/count_median", band.count_median);
  run.write(g + "/count_high", band.count_high);
  run.write(g + "/delta_seg_low", band.delta_low);
  run.write(g + "/delta_seg_median", band.delta_median);
  run.write(g + "/delta_seg_high", band.delta_high);
  std::vector<double> when, where;
  for (const FirstMerging& m : band.mergings) when.push_back(m.rotations), where.push_back(m.position);
  run.write(g + "/first_merging_rotations", when);
  run.write(g + "/first_merging_position", where);
  run.set_attr(g, "level", band.level);
  run.set_attr(g, "draws", static_cast<std::int64_t>(band.draws));
  run.set_attr(g, "failed", static_cast<std::int64_t>(band.failed));
  run.set_attr(g, "redrawn", static_cast<std::int64_t>(band.redrawn));
  run.set_attr(g, "after_rotations", band.after_rotations);
  run.set_attr(g, "run_frames", static_cast<std::int64_t>(band.run_frames));
  run.set_attr(g, "merging_low", band.merging_low);
  run.set_attr(g, "merging_median", band.merging_median);
  run.set_attr(g, "merging_high", band.merging_high);
  run.set_attr(g, "merging_fraction", band.merging_fraction);
  run.set_attr(g, "left_fraction", band.left_fraction);
  run.set_attr(g, "covered_frames", static_cast<std::int64_t>(coverage.frames));
  run.set_attr(g, "count_inside", static_cast<std::int64_t>(coverage.count_inside));
  run.set_attr(g, "delta_seg_inside", static_cast<std::int64_t>(coverage.delta_inside));
  run.set_attr(g, "run_merging_rotations", coverage.merging.rotations);
  run.set_attr(g, "run_merging_position", coverage.merging.position);
  run.set_attr(g, "merging_covered", static_cast<std::int64_t>(coverage.merging_covered));
  run.set_attr(g, "side_agrees", static_cast<std::int64_t>(coverage.side_agrees));
}

}  // namespace drumseg::coupling
