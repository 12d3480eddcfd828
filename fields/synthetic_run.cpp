#include "fields/synthetic_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

namespace drumseg::fields {

namespace {

// An L-band slice holds the S-band slice's volume (SyntheticRun::small_per_slice), mostly large
// grains (volume ratio 8 for R_L = 2 R_S).
constexpr double size_ratio_cubed = 8;
constexpr double small_radius = 2.4e-3, large_radius = 4.8e-3;
// Small-grain concentration inside an L-band relative to an S-band (a core's worth).
constexpr double large_band_level = 0.3;
constexpr double core_large = 5;  // large grains in a slice's core

struct Layout {
  double x1, x2, x3, x4;  // interfaces, fractions of l: S [0,x1] L [x1,x2] S [x2,x3] L [x3,x4] S [x4,1]
  bool merged;
};

Layout layout_at(const SyntheticRun& s, double rot) {
  const double wave = s.oscillating ? s.amplitude * std::sin(2 * std::numbers::pi * rot / s.period_rotations) : 0;
  const double middle = std::max(0.0, 0.1 * (1 - rot / s.merge_rotations));
  return {0.15 + wave, 0.5 - 0.5 * middle, 0.5 + 0.5 * middle, 0.85 + wave, middle <= 0};
}

// Smoothed indicator of the S-bands at x (fraction of l); interfaces `width` wide.
double small_indicator(const Layout& L, double x, double width) {
  const auto step = [&](double edge) { return 0.5 * (1 + std::tanh((x - edge) / width)); };
  double s = 1 - step(L.x1) + step(L.x4);
  if (!L.merged) s += step(L.x2) - step(L.x3);
  return std::clamp(s, 0.0, 1.0);
}

double core_at(const SyntheticRun& s, double rot) {
  return s.core_start + (s.core_end - s.core_start) * rot / s.rotations;
}

void write_scene(h5::File& f, const SyntheticRun& s) {
  f.create_group("/scene");
  f.set_attr("/scene", "drum.length", s.length);
  f.set_attr("/scene", "drum.radius", s.radius);
  f.set_attr("/scene", "grains.small_radius", small_radius);
  f.set_attr("/scene", "grains.large_radius", large_radius);
  f.set_attr("/scene", "grains.volume_ratio", 1.0);
  f.set_attr("/scene", "output.slices", static_cast<double>(s.slices));
  f.set_attr("/scene", "output.sample_interval", s.sample_interval);
  f.set_attr("/scene", "source", std::string("synthetic"));
  f.write_string("/scene/toml", "# synthetic run (fields/synthetic_run.hpp)\n");
}

void write_snapshot(h5::File& f, const SyntheticRun& s, int index, double rot, std::mt19937_64& rng) {
  const Layout L = layout_at(s, rot);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> x, y, z, r;
  std::vector<std::uint8_t> species;
  std::vector<std::int64_t> id;
  std::vector<std::int32_t> label;
  const auto place_in_bed = [&](double radius) {
    // Uniform in the circular segment below the bed's flat surface at y = -0.3 R_d.
    for (;;) {
      const double px = (2 * u(rng) - 1) * (s.radius - radius), py = -(s.radius - radius) * u(rng);
      if (px * px + py * py < (s.radius - radius) * (s.radius - radius) && py < -0.3 * s.radius) {
        x.push_back(px);
        y.push_back(py);
        return;
      }
    }
  };
  // Large grains keep their side: the first half live in the left L-band, the rest in the right
  // one; after the merging both halves share the single L-band, left half on its left.
  for (int g = 0; g < s.large_grains; ++g) {
    const bool left = g < s.large_grains / 2;
    const double q = u(rng);
    double lo = left ? L.x1 : L.x3, hi = left ? L.x2 : L.x4;
    if (L.merged) {
      const double mid = 0.5 * (L.x1 + L.x4);
      lo = left ? L.x1 : mid;
      hi = left ? mid : L.x4;
    }
    place_in_bed(large_radius);
    z.push_back(s.length * (lo + q * (hi - lo)));
    r.push_back(large_radius);
    species.push_back(1);
    id.push_back(g);
    label.push_back(left ? 0 : 1);  // the L-band the grain starts in
  }
  for (int g = 0; g < s.small_grains; ++g) {
    double zz;
    do zz = u(rng);
    while (small_indicator(L, zz, 0.01) < 0.5);
    place_in_bed(small_radius);
    z.push_back(s.length * zz);
    r.push_back(small_radius);
    species.push_back(0);
    id.push_back(s.large_grains + g);
    label.push_back(-1);
  }
  char name[32];
  std::snprintf(name, sizeof name, "/snapshots/%05d", index);
  const std::string g = name;
  f.write(g + "/x", x);
  f.write(g + "/y", y);
  f.write(g + "/z", z);
  const std::vector<double> zero(x.size(), 0.0);
  f.write(g + "/vx", zero);
  f.write(g + "/vy", zero);
  f.write(g + "/vz", zero);
  f.write(g + "/radius", r);
  f.write(g + "/species", species);
  f.write(g + "/id", id);
  f.write(g + "/label", label);
  f.set_attr(g, "rotations", rot);
  f.set_attr(g, "time", rot);
}

}  // namespace

void write_synthetic_run(const std::string& path, const SyntheticRun& s) {
  h5::File f = h5::File::create(path);
  write_scene(f, s);
  const auto nz = static_cast<std::size_t>(s.slices);
  const auto frames = static_cast<std::size_t>(std::lround(s.rotations / s.sample_interval)) + 1;
  std::vector<double> z(nz), rot(frames), c, core;
  std::vector<std::int32_t> ns, nl, nsc, nlc;
  for (std::size_t j = 0; j < nz; ++j) z[j] = s.length * (static_cast<double>(j) + 0.5) / static_cast<double>(nz);
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> noise(0, s.noise);
  const auto count = [&](double mean) { return static_cast<std::int32_t>(std::max(0.0, std::round(mean + noise(rng)))); };
  for (std::size_t i = 0; i < frames; ++i) {
    rot[i] = static_cast<double>(i) * s.sample_interval;
    const Layout L = layout_at(s, rot[i]);
    const double core_l = core_at(s, rot[i]);
    for (std::size_t j = 0; j < nz; ++j) {
      const double ind = small_indicator(L, z[j] / s.length, 1.0 / static_cast<double>(nz));
      const double level = large_band_level + (1 - large_band_level) * ind;
      const double fraction = ind + (1 - ind) * core_l;  // S-band cores are all small grains
      c.push_back(level);
      core.push_back(fraction);
      ns.push_back(count(s.small_per_slice * level));
      nl.push_back(count(s.small_per_slice * (1 - level) / size_ratio_cubed));
      nlc.push_back(static_cast<std::int32_t>(core_large));
      // Small grains that make the core's small volume fraction `fraction` next to core_large large ones.
      nsc.push_back(static_cast<std::int32_t>(std::lround(core_large * size_ratio_cubed * fraction / std::max(1e-3, 1 - fraction))));
    }
  }
  f.write("/fields/z", z);
  f.write("/fields/rotations", rot);
  std::vector<double> t(rot);
  f.write("/fields/t", t);
  const std::vector<hsize_t> dims{frames, nz};
  if (s.counts) {
    f.write("/fields/n_small", ns, dims);
    f.write("/fields/n_large", nl, dims);
    f.write("/fields/n_small_core", nsc, dims);
    f.write("/fields/n_large_core", nlc, dims);
  } else {
    f.write("/fields/c_small", c, dims);
    f.write("/fields/core_small", core, dims);
  }
  if (s.snapshot_interval > 0) {
    int index = 0;
    for (double r = 0; r <= s.rotations + 1e-9; r += s.snapshot_interval) write_snapshot(f, s, index++, r, rng);
  }
  f.close();
}

}  // namespace drumseg::fields
