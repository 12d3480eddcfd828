// The walls' one interface (dem/walls.hpp) against their geometry worked by hand: the overlap, the
// normal into the wall and the wall surface's velocity at the contact, for the cylinder and both
// caps, turning and at rest; the periodic axis' wrap; and wall_force as the law's force on a grain
// at rest.
#include "dem/walls.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace drumseg::dem;

namespace {

// Exact in binary, so that the expected values below are exact too, except where a square root or
// division enters (then 1e-15, a few ulps of numbers of order one).
constexpr double tol = 1e-15;

TEST(Walls, CylinderContactIsTheRadialOverlapAndTheSurfaceVelocity) {
  const Cylinder c{{{PairCoefficients{}, PairCoefficients{}}}, 2.0, 0.5};
  // A grain of radius 0.25 at (1.5, 1.0): rho = sqrt(3.25), overlap rho - (2 - 0.25).
  const double rho = std::sqrt(3.25);
  const WallContact k = c.contact(1.5, 1.0, 7.0, 0.25);
  EXPECT_NEAR(k.delta, rho - 1.75, tol);
  EXPECT_NEAR(k.nx, 1.5 / rho, tol);
  EXPECT_NEAR(k.ny, 1.0 / rho, tol);
  EXPECT_EQ(k.nz, 0.0);
  // The surface at radius 2 turning at 0.5 rad/s about +z: omega R (-n_y, n_x).
  EXPECT_NEAR(k.ux, -0.5 * 2.0 * (1.0 / rho), tol);
  EXPECT_NEAR(k.uy, 0.5 * 2.0 * (1.5 / rho), tol);
  // On the axis the grain is far from the cylinder, with a finite normal.
  const WallContact axis = c.contact(0.0, 0.0, 0.0, 0.25);
  EXPECT_LT(axis.delta, 0.0);
  EXPECT_TRUE(std::isfinite(axis.nx) && std::isfinite(axis.ny));
}

TEST(Walls, CapsFaceTheirGrainsAndTurnOrRest) {
  const WallCoefficients none{{PairCoefficients{}, PairCoefficients{}}};
  const Cap<-1> low{none, 0.0, 0.5};
  const Cap<1> high{none, 4.0, 0.0};
  const WallContact lo = low.contact(1.0, -2.0, 0.125, 0.25);
  EXPECT_EQ(lo.delta, 0.125);  // 0 + 0.25 - 0.125
  EXPECT_EQ(lo.nz, -1.0);
  EXPECT_EQ(lo.ux, 1.0);  // -omega y
  EXPECT_EQ(lo.uy, 0.5);  // omega x
  const WallContact hi = high.contact(1.0, -2.0, 3.5, 0.25);
  EXPECT_EQ(hi.delta, -0.25);  // 3.5 + 0.25 - 4: not touching
  EXPECT_EQ(hi.nz, 1.0);
  EXPECT_EQ(hi.ux, 0.0);  // at rest
  EXPECT_EQ(hi.uy, 0.0);
}

TEST(Walls, PeriodicAxisWrapsIntoItsPeriod) {
  const PeriodicAxis axis{4.0};
  EXPECT_EQ(axis.wrap(5.0), 1.0);
  EXPECT_EQ(axis.wrap(-1.0), 3.0);
  EXPECT_EQ(axis.wrap(2.5), 2.5);
}

TEST(Walls, WallForceIsTheLawsForceAndZeroAwayFromTheWall) {
  const PairCoefficients c{1000.0, 0.0, 0.5, 6.0};
  const WallCoefficients both{{c, c}};
  const Cap<-1> low{both, 0.0, 0.0};
  // A grain at rest pressed 1e-3 into the low cap: F = k delta, pushing it up (+z), no torque.
  const WallForce f = wall_force(low.coefficients(false), low.contact(0.0, 0.0, 0.249, 0.25), 0.25, 0, 0, 0, 0, 0, 0);
  EXPECT_NEAR(f.fz, 1000.0 * 1e-3, 1e-12);
  EXPECT_EQ(f.fx, 0.0);
  EXPECT_EQ(f.fy, 0.0);
  EXPECT_EQ(f.tx, 0.0);
  const WallForce away = wall_force(low.coefficients(true), low.contact(0.0, 0.0, 1.0, 0.25), 0.25, 1, 2, 3, 4, 5, 6);
  EXPECT_EQ(away.fx, 0.0);
  EXPECT_EQ(away.fz, 0.0);
  EXPECT_EQ(away.tz, 0.0);
}

}  // namespace
