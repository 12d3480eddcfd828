#include "dem/fill.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace drumseg::dem {

namespace {
constexpr double random_packing_fraction = 0.6;  // solid fraction of a settled bed
constexpr double insertion_gap_fraction = 0.02;  // of the small radius, between inserted grains
}  // namespace

std::uint64_t Random::next() {  // splitmix64
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

GrainCounts grain_counts(const Scene& scene) {
  const auto& g = scene.grains;
  if (g.n_small > 0 && g.n_large > 0) return {g.n_small, g.n_large};
  const SpeciesProperties sp = species_properties(scene);
  const double drum = std::numbers::pi * scene.drum.radius * scene.drum.radius * scene.drum.length;
  const double solid = scene.drum.fill_fraction * random_packing_fraction * drum;
  const double v_small = solid * g.volume_ratio / (1 + g.volume_ratio);
  const double v_large = solid - v_small;
  const auto volume = [&](int s) { return sp.mass[s] / g.density; };
  return {std::llround(v_small / volume(small)), std::llround(v_large / volume(large))};
}

EngineConfig engine_config(const Scene& scene) {
  EngineConfig c;
  c.drum_radius = scene.drum.radius;
  c.drum_length = scene.drum.length;
  c.periodic = scene.drum.axis == Axis::periodic;
  c.caps_rotate = scene.drum.caps_rotate;
  c.gravity = {0, -scene.drum.gravity, 0};
  c.skin = scene.neighbour.skin;
  c.table = make_contact_table(scene);
  c.species = species_properties(scene);
  return c;
}

void insert_grains(Engine& engine, const Scene& scene) {
  const GrainCounts counts = grain_counts(scene);
  const SpeciesProperties sp = species_properties(scene);
  const double rd = scene.drum.radius, l = scene.drum.length;
  const double gap = insertion_gap_fraction * sp.radius[small];
  const double solid = counts.small * sp.mass[small] / scene.grains.density +
                       counts.large * sp.mass[large] / scene.grains.density;
  // Top of the insertion layer: the disc segment below it holds the solid at the requested
  // loose fraction.
  const double target = solid / (scene.fill.insert_solid_fraction * std::numbers::pi * rd * rd * l);
  const auto segment_fraction = [rd](double y) {
    const double h = y + rd;
    return (rd * rd * std::acos((rd - h) / rd) - (rd - h) * std::sqrt(std::max(0.0, 2 * rd * h - h * h))) /
           (std::numbers::pi * rd * rd);
  };
  double y_top = -rd;
  while (y_top < rd && segment_fraction(y_top) < target) y_top += 1e-3 * rd;

  const double cell = 2 * sp.radius[large] + gap;
  std::unordered_map<std::int64_t, std::vector<int>> grid;
  std::vector<double> px, py, pz, pr;
  const auto key = [](int ix, int iy, int iz) {
    return (static_cast<std::int64_t>(ix) * 4096 + iy) * 1048576 + iz;
  };
  const auto fits = [&](double x, double y, double z, double r) {
    const int ix = static_cast<int>(std::floor(x / cell)), iy = static_cast<int>(std::floor(y / cell)),
              iz = static_cast<int>(std::floor(z / cell));
    for (int a = ix - 1; a <= ix + 1; ++a)
      for (int b = iy - 1; b <= iy + 1; ++b)
        for (int c = iz - 1; c <= iz + 1; ++c) {
          const auto it = grid.find(key(a, b, c));
          if (it == grid.end()) continue;
          for (int k : it->second) {
            const double dmin = r + pr[k] + gap;
            const double dx = px[k] - x, dy = py[k] - y, dz = pz[k] - z;
            if (dx * dx + dy * dy + dz * dz < dmin * dmin) return false;
          }
        }
    return true;
  };

  Random rng(scene.seed);
  std::int64_t next_id = 0;
  for (const auto& [species, count] : {std::pair{large, counts.large}, std::pair{small, counts.small}}) {
    const double r = sp.radius[species];
    const double reach = rd - r - gap;
    // Kept off z = 0 and z = l: caps there, or a periodic image of a grain near the other end.
    const double z_lo = r + gap, z_hi = l - r - gap;
    int failures = 0;
    for (std::int64_t placed = 0; placed < count;) {
      const double x = rng.uniform(-reach, reach);
      const double y = rng.uniform(-reach, std::min(y_top, reach));
      const double z = rng.uniform(z_lo, z_hi);
      if (x * x + y * y > reach * reach) continue;
      if (!fits(x, y, z, r)) {
        if (++failures > 2000) {
          if (y_top >= reach)
            throw std::runtime_error("grains: cannot place " + std::to_string(counts.small) + " small and " +
                                     std::to_string(counts.large) +
                                     " large grains without overlap; lower the counts or drum.fill_fraction");
          y_top = std::min(y_top + 0.02 * rd, reach);
          failures = 0;
        }
        continue;
      }
      failures = 0;
      const int k = static_cast<int>(px.size());
      px.push_back(x);
      py.push_back(y);
      pz.push_back(z);
      pr.push_back(r);
      grid[key(static_cast<int>(std::floor(x / cell)), static_cast<int>(std::floor(y / cell)),
               static_cast<int>(std::floor(z / cell)))]
          .push_back(k);
      engine.add(species, x, y, z, next_id++);
      ++placed;
    }
  }
  engine.rebuild();
  engine.compute_forces();
}

SettleReport settle(Engine& engine, const Scene& scene, const std::function<void(double)>& progress) {
  const double dt = engine.dt();
  const double t_fall = std::sqrt(2 * 2 * scene.drum.radius / std::max(scene.drum.gravity, 1e-12));
  const std::int64_t check_every = std::max<std::int64_t>(1, std::llround(0.01 / dt));
  const std::int64_t max_steps = std::llround(scene.fill.max_settle_time / dt);
  const double n = static_cast<double>(engine.particles().size());
  engine.set_omega(0);
  SettleReport rep;
  for (std::int64_t s = 0; s < max_steps;) {
    const Engine::Advanced a =
        engine.advance(std::min(check_every - s % check_every, max_steps - s), scene.time.max_overlap);
    s += a.steps;
    if (!(a.max_overlap <= scene.time.max_overlap)) {
      rep.steps = s;
      rep.time = s * dt;
      rep.failure = "overlap above time.max_overlap = " + std::to_string(scene.time.max_overlap) +
                    " of a radius: " + engine.describe_worst_contact();
      break;
    }
    const Energy e = engine.energy();
    rep.steps = s;
    rep.time = s * dt;
    rep.kinetic_per_grain = (e.translational + e.rotational) / n;
    if (progress) progress(rep.time);
    if (rep.time >= t_fall && rep.kinetic_per_grain < scene.fill.settle_energy) {
      rep.settled = true;
      break;
    }
  }
  return rep;
}

}  // namespace drumseg::dem
