// Filling the drum: grains placed at random, without overlap, in a loose layer over the lower
// part of the drum along the whole axis, then poured (they fall and settle under gravity with
// the drum at rest). Reproducible from the scene's seed.
#pragma once

#include "dem/engine.hpp"
#include "dem/scene.hpp"

#include <cstdint>
#include <functional>
#include <string>

namespace drumseg::dem {

struct GrainCounts {
  std::int64_t small = 0, large = 0;
};
// From grains.n_small/n_large, or from drum.fill_fraction (bed = solid / 0.6) and volume_ratio.
GrainCounts grain_counts(const Scene& scene);

EngineConfig engine_config(const Scene& scene);

// Random sequential addition; large grains first so that they find room.
void insert_grains(Engine& engine, const Scene& scene);

struct SettleReport {
  std::int64_t steps = 0;
  double time = 0;                // s
  double kinetic_per_grain = 0;   // J, at the end
  bool settled = false;           // reached fill.settle_energy before fill.max_settle_time
  std::string failure;            // why settling stopped early: an overlap past time.max_overlap
};
// Runs the drum at rest until the mean kinetic energy per grain falls below the threshold
// (after at least the time to fall one drum diameter). `progress(time)` is called now and then.
SettleReport settle(Engine& engine, const Scene& scene,
                    const std::function<void(double)>& progress = {});

// A seeded generator whose doubles are the same on every platform.
class Random {
public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  double uniform(double a, double b) { return a + (b - a) * ((next() >> 11) * 0x1.0p-53); }

private:
  std::uint64_t state_;
};

}  // namespace drumseg::dem
