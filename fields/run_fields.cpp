#include "fields/run_fields.hpp"

#include "fields/band_history.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace drumseg::fields {

namespace {

SpaceTimeField with_values(const SpaceTimeField& shape, std::vector<double> values) {
  SpaceTimeField f = shape;
  f.values = std::move(values);
  return f;
}

std::vector<double> as_doubles(const std::vector<std::int32_t>& counts) {
  return std::vector<double>(counts.begin(), counts.end());
}

// Core small-grain volume fraction from counts; NaN where the core of a slice holds no grain.
std::vector<double> core_fraction_from_counts(const h5::File& run) {
  const auto ns = run.read<std::int32_t>("/fields/n_small_core");
  const auto nl = run.read<std::int32_t>("/fields/n_large_core");
  const double rs = run.attr_double("/scene", "grains.small_radius");
  const double rl = run.attr_double("/scene", "grains.large_radius");
  const double vs = rs * rs * rs, vl = rl * rl * rl;  // the common 4/3 pi cancels
  std::vector<double> fraction(ns.size());
  for (std::size_t i = 0; i < ns.size(); ++i) {
    const double small = ns[i] * vs, total = small + nl[i] * vl;
    fraction[i] = total > 0 ? small / total : std::nan("");
  }
  return fraction;
}

}  // namespace

RunFields read_run_fields(const h5::File& run) {
  SpaceTimeField shape;
  shape.z = run.read<double>("/fields/z");
  shape.rotations = run.read<double>("/fields/rotations");
  shape.length = run.attr_double("/scene", "drum.length");
  RunFields out;
  if (run.exists("/fields/c_small")) {
    out.small = with_values(shape, run.read<double>("/fields/c_small"));
  } else if (run.exists("/fields/n_small")) {
    out.small = with_values(shape, as_doubles(run.read<std::int32_t>("/fields/n_small")));
  } else {
    throw std::runtime_error(run.path() + ": neither /fields/c_small nor /fields/n_small");
  }
  // A run killed between appends may hold one more row in some datasets; analyse whole frames.
  const std::size_t frames = std::min(shape.n_t(), out.small.values.size() / shape.n_z());
  const auto trim = [&](SpaceTimeField& f) {
    f.rotations.resize(frames);
    f.values.resize(frames * f.n_z());
  };
  trim(out.small);
  out.small.check(run.path().c_str());
  if (run.exists("/fields/core_small")) {
    out.core = with_values(shape, run.read<double>("/fields/core_small"));
  } else if (run.exists("/fields/n_small_core") && run.exists("/fields/n_large_core")) {
    out.core = with_values(shape, core_fraction_from_counts(run));
  }
  if (out.core) {
    if (out.core->values.size() < frames * shape.n_z())
      throw std::runtime_error(run.path() + ": core field has fewer frames than the concentration");
    trim(*out.core);
  }
  if (!run.exists("/fields/c_small") && run.exists("/fields/n_large")) {
    SpaceTimeField large = with_values(shape, as_doubles(run.read<std::int32_t>("/fields/n_large")));
    if (large.values.size() < frames * shape.n_z())
      throw std::runtime_error(run.path() + ": /fields/n_large has fewer frames than /fields/n_small");
    trim(large);
    const double rs = run.attr_double("/scene", "grains.small_radius");
    const double rl = run.attr_double("/scene", "grains.large_radius");
    out.noise = mixture_noise(out.small, large, rs * rs * rs, rl * rl * rl);
  }
  if (run.has_attr("/scene", "grains.volume_ratio")) {
    const double ratio = run.attr_double("/scene", "grains.volume_ratio");
    out.mixed_small_fraction = ratio / (1 + ratio);
  }
  return out;
}

std::vector<std::vector<Band>> band_frames(const RunFields& fields, const BandOptions& options) {
  return fields.noise ? lasting_band_frames(fields.small, fields.noise->sd, options)
                      : detect_band_frames(fields.small, options);
}

}  // namespace drumseg::fields
