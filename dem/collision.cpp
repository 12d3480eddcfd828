#include "dem/collision.hpp"

#include "dem/engine.hpp"
#include "dem/fill.hpp"

#include <algorithm>
#include <stdexcept>

namespace drumseg::dem {

CollisionResult simulate_collision(const Scene& scene, PairKind kind, double speed) {
  EngineConfig cfg = engine_config(scene);
  const double r_max = std::max(cfg.species.radius[small], cfg.species.radius[large]);
  // A drum so wide that only the collision under study can touch anything.
  cfg.drum_radius = 20 * r_max;
  cfg.drum_length = 20 * r_max;
  cfg.periodic = false;
  cfg.gravity = {0, 0, 0};
  Engine engine(cfg);

  const bool wall = kind == PairKind::SW || kind == PairKind::LW;
  const Species a = (kind == PairKind::LL || kind == PairKind::LW) ? large : small;
  const Species b = kind == PairKind::SS ? small : large;
  const double ra = cfg.species.radius[a], rb = cfg.species.radius[b];
  const double gap = 0.5 * (ra + rb) * 1e-3 + 2 * speed * engine.dt();
  const double zc = 0.5 * cfg.drum_length;
  if (wall) {
    engine.add(a, 0, 0, ra + gap, 0);
  } else {
    engine.add(a, 0, 0, zc - 0.5 * gap - ra, 0);
    engine.add(b, 0, 0, zc + 0.5 * gap + rb, 1);
  }
  Particles& p = engine.particles();
  const double approach_a = wall ? -speed : 0.5 * speed;
  p.vz[0] = approach_a;
  if (!wall) p.vz[1] = -0.5 * speed;
  engine.rebuild();
  engine.compute_forces();

  const auto find = [&](std::int64_t id) {
    return static_cast<std::size_t>(std::find(p.id.begin(), p.id.end(), id) - p.id.begin());
  };
  // Overlap and relative normal speed (positive = approaching), in the engine's current order.
  const auto overlap = [&]() {
    const std::size_t i = find(0);
    if (wall) return ra - p.z[i];
    const std::size_t j = find(1);
    return ra + rb - (p.z[j] - p.z[i]);
  };
  const auto approach = [&]() {
    const std::size_t i = find(0);
    if (wall) return -p.vz[i];
    return p.vz[i] - p.vz[find(1)];
  };

  CollisionResult res;
  double t_in = -1, prev = overlap();
  const double dt = engine.dt();
  const double v_before = approach();
  const std::int64_t max_steps = 1000000;
  for (std::int64_t s = 1; s <= max_steps; ++s) {
    engine.step();
    const double d = overlap();
    res.max_overlap = std::max(res.max_overlap, d);
    if (t_in < 0 && d > 0) t_in = (s - 1) * dt + dt * prev / (prev - d);
    if (t_in >= 0 && d <= 0) {
      const double t_out = (s - 1) * dt + dt * prev / (prev - d);
      res.duration = t_out - t_in;
      res.restitution = -approach() / v_before;
      return res;
    }
    prev = d;
  }
  throw std::runtime_error("collision did not end within " + std::to_string(max_steps) + " steps");
}

}  // namespace drumseg::dem
