// Two-body collisions run through the engine's own force loop: the restitution coefficient and
// contact time that `drumseg contacts` reports next to the analytic values, and that the tests
// check against the damped oscillator.
#pragma once

#include "dem/scene.hpp"

namespace drumseg::dem {

enum class PairKind { SS = 0, SL = 1, LL = 2, SW = 3, LW = 4 };

struct CollisionResult {
  double restitution = 0;  // separation speed / approach speed along the normal
  double duration = 0;     // s, from first touch to separation (crossings interpolated)
  double max_overlap = 0;  // m
};

// A head-on collision at `speed` (m/s), gravity off, drum at rest, the scene's dt and law.
// A grain-wall collision hits an end cap.
CollisionResult simulate_collision(const Scene& scene, PairKind kind, double speed);

}  // namespace drumseg::dem
