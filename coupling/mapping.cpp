#include "coupling/mapping.hpp"

#include "fields/slice_noise.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace drumseg::coupling {

namespace h5 = fields::h5;

namespace {

std::vector<double> counts(const h5::File& run, const std::string& path) {
  const auto n = run.read<std::int32_t>(path);
  return {n.begin(), n.end()};
}

// Small-grain volume fraction from counts (NaN where the slice or its core holds no grain) and
// the random-mixture standard deviation at those counts.
ObservedField volume_fraction(const h5::File& run, const std::string& name, const std::string& small,
                              const std::string& large) {
  const auto ns = counts(run, small), nl = counts(run, large);
  if (ns.size() != nl.size()) throw std::invalid_argument(run.path() + ": " + small + " and " + large + " differ in size");
  const double rs = run.attr_double("/scene", "grains.small_radius");
  const double rl = run.attr_double("/scene", "grains.large_radius");
  const double vs = rs * rs * rs, vl = rl * rl * rl;  // 4/3 pi cancels
  ObservedField f;
  f.name = name;
  f.values.resize(ns.size());
  f.sigma.resize(ns.size());
  f.volume.resize(ns.size());
  f.volume_ratio = vl / vs;
  for (std::size_t i = 0; i < ns.size(); ++i) {
    const double s = ns[i] * vs, total = s + nl[i] * vl;
    f.values[i] = total > 0 ? s / total : std::nan("");
    f.sigma[i] = std::sqrt(fields::slice_variance(ns[i], nl[i], vs, vl));
    f.volume[i] = ns[i] + nl[i] * f.volume_ratio;
  }
  return f;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// The first rotation at which the one-rotation running mean of the radial segregation index
// reaches 90 % of its median over the run's second half.
double settled_from_rsi(const std::vector<double>& rsi, const std::vector<double>& rotations) {
  const std::size_t n = std::min(rsi.size(), rotations.size());
  if (n < 4) return rotations.empty() ? 0.0 : rotations.front();
  const double target = 0.9 * median(std::vector<double>(rsi.begin() + n / 2, rsi.begin() + n));
  std::vector<double> running(n);
  for (std::size_t i = 0; i < n; ++i) {
    double sum = 0;
    int k = 0;
    for (std::size_t j = 0; j < n; ++j)
      if (std::abs(rotations[j] - rotations[i]) <= 0.5) sum += rsi[j], ++k;
    running[i] = sum / k;
  }
  std::size_t first = 0;
  while (first + 1 < n && running[first] < target) ++first;
  return rotations[first];
}

}  // namespace

void set_noise(ObservedField& f, int cells) {
  f.correlation = correlation_from_differences(f.values, cells);
  f.noise = frame_noise(f.values, cells) / std::sqrt(1 - f.correlation);
}

double frame_noise(const std::vector<double>& values, int cells) {
  double sum = 0, sum2 = 0;
  long n = 0;
  for (std::size_t i = cells; i < values.size(); ++i) {
    const double d = values[i] - values[i - cells];
    if (std::isnan(d)) continue;
    sum += d;
    sum2 += d * d;
    ++n;
  }
  if (n < 2) return 0;
  const double mean = sum / n;
  return std::sqrt(std::max(sum2 / n - mean * mean, 0.0) / 2);
}

double correlation_from_differences(const std::vector<double>& values, int cells) {
  std::vector<double> d(values.size() >= static_cast<std::size_t>(cells) ? values.size() - cells : 0);
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = values[i + cells] - values[i];
  const double r = fields::frame_autocorrelation(d, cells);
  return std::clamp(1 + 2 * r, 0.0, kMaxCorrelation);
}

Observations read_observations(const h5::File& run, std::optional<double> phi_mid, std::optional<double> phi_amp) {
  Observations obs;
  if (!run.exists("/fields/z") || !run.exists("/fields/rotations"))
    throw std::invalid_argument(run.path() + ": no /fields/z or /fields/rotations (not a run file)");
  obs.cells = static_cast<int>(run.read<double>("/fields/z").size());
  obs.rotations = run.read<double>("/fields/rotations");
  obs.length = run.attr_double("/scene", "drum.length");
  obs.small.name = "c_small";
  const bool continuum = run.exists("/fields/c_small");
  if (continuum) obs.small.values = run.read<double>("/fields/c_small");
  else if (run.exists("/fields/n_small") && run.exists("/fields/n_large"))
    obs.small = volume_fraction(run, "c_small", "/fields/n_small", "/fields/n_large");
  else
    throw std::invalid_argument(run.path() + ": neither /fields/c_small nor /fields/n_small and n_large");
  // A run killed between appends may hold one more row in some datasets; use whole frames.
  const std::size_t frames = std::min(obs.rotations.size(), obs.small.values.size() / obs.cells);
  if (frames < 3) throw std::invalid_argument(run.path() + ": fewer than 3 frames");
  obs.rotations.resize(frames);
  const auto take = [&](ObservedField f) -> std::optional<ObservedField> {
    if (f.values.size() < frames * obs.cells) return std::nullopt;
    f.values.resize(frames * obs.cells);
    if (!f.sigma.empty()) f.sigma.resize(frames * obs.cells), f.volume.resize(frames * obs.cells);
    return f;
  };
  obs.small = *take(obs.small);
  const auto plain = [&](const std::string& name, const std::string& path) {
    ObservedField f;
    f.name = name;
    f.values = run.read<double>(path);
    return take(std::move(f));
  };
  if (run.exists("/fields/angle")) obs.angle = plain("angle", "/fields/angle");
  if (run.exists("/fields/core_small")) obs.core = plain("core_small", "/fields/core_small");
  else if (run.exists("/fields/n_small_core") && run.exists("/fields/n_large_core"))
    obs.core = take(volume_fraction(run, "core_small", "/fields/n_small_core", "/fields/n_large_core"));
  for (ObservedField* f : {&obs.small, obs.angle ? &*obs.angle : nullptr, obs.core ? &*obs.core : nullptr})
    if (f) set_noise(*f, obs.cells);

  // A continuum run carries its model's map; a DEM run maps the mixture's small-grain fraction to
  // u = 0 and pure bands of either kind to u = +-1 (as far as the mixture allows).
  double mid = 0.5, amp = 0.5;
  if (run.has_attr("/scene", "phi_mid") && run.has_attr("/scene", "phi_amp")) {
    mid = run.attr_double("/scene", "phi_mid");
    amp = run.attr_double("/scene", "phi_amp");
  } else if (run.has_attr("/scene", "grains.volume_ratio")) {
    const double ratio = run.attr_double("/scene", "grains.volume_ratio");
    mid = ratio / (1 + ratio);
    amp = std::min(mid, 1 - mid);
  }
  obs.phi_mid = phi_mid.value_or(mid);
  obs.phi_amp = phi_amp.value_or(amp);
  if (run.has_attr("/scene", "angle_unit")) obs.angle_unit = run.attr_double("/scene", "angle_unit");
  if (!(obs.phi_amp > 0)) throw std::invalid_argument("phi_amp must be > 0");
  obs.settled_rotations = run.exists("/series/rsi") ? settled_from_rsi(run.read<double>("/series/rsi"), obs.rotations)
                                                    : obs.rotations.front();
  return obs;
}

std::vector<double> start_profile(const Observations& obs, const std::vector<double>& values, double t0,
                                  double half_width) {
  std::vector<int> frames;
  for (int f = 0; f < obs.frames(); ++f)
    if (std::abs(obs.rotations[f] - t0) <= half_width) frames.push_back(f);
  // At least the 3 frames nearest t0.
  if (frames.size() < 3) {
    frames.clear();
    std::vector<int> order(obs.frames());
    for (int f = 0; f < obs.frames(); ++f) order[f] = f;
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      return std::abs(obs.rotations[a] - t0) < std::abs(obs.rotations[b] - t0);
    });
    frames.assign(order.begin(), order.begin() + std::min<std::size_t>(3, order.size()));
  }
  std::vector<double> profile(obs.cells);
  for (int i = 0; i < obs.cells; ++i) {
    double n = 0, st = 0, sv = 0, stt = 0, stv = 0;
    for (int f : frames) {
      const double v = values[static_cast<std::size_t>(f) * obs.cells + i];
      if (std::isnan(v)) continue;
      const double t = obs.rotations[f] - t0;
      n += 1, st += t, sv += v, stt += t * t, stv += t * v;
    }
    const double det = n * stt - st * st;
    profile[i] = n == 0 ? std::nan("") : det > 1e-12 * n * n ? (stt * sv - st * stv) / det : sv / n;
  }
  return profile;
}

}  // namespace drumseg::coupling
