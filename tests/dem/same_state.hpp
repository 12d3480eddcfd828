// Two engines' grains compared bit for bit, for the tests that hold two runs to each other.
#pragma once

#include "dem/engine.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace drumseg::dem {

// Every array of two engines' grains, bit for bit (== on doubles: the same value; a NaN fails).
inline void expect_same_state(const Engine& a, const Engine& b) {
  const Particles &p = a.particles(), &q = b.particles();
  ASSERT_EQ(p.size(), q.size());
  ASSERT_EQ(a.step_count(), b.step_count());
  const std::vector<double> Particles::*arrays[] = {&Particles::x,  &Particles::y,  &Particles::z,  &Particles::vx,
                                                    &Particles::vy, &Particles::vz, &Particles::wx, &Particles::wy,
                                                    &Particles::wz, &Particles::fx, &Particles::fy, &Particles::fz,
                                                    &Particles::tx, &Particles::ty, &Particles::tz};
  for (const auto array : arrays)
    for (std::size_t i = 0; i < p.size(); ++i) ASSERT_EQ((p.*array)[i], (q.*array)[i]) << "grain " << i;
  EXPECT_EQ(p.id, q.id);
}

}  // namespace drumseg::dem
