// The calibrated AIC margin: the table holds what its definition says (at most kFalseSelectionRate
// of each grid point's null replicas above its margin, the margin >= 0), a case at a grid point
// gets that point's margin, and one outside the grid the table's largest, said so.
#include "coupling/selection_margin.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace drumseg::coupling {
namespace {

TEST(SelectionMargin, AGridPointGetsItsOwnMarginAndAFarCaseTheLargest) {
  const CalibratedMargin at = calibrated_margin(12, 28, 0.14);
  EXPECT_TRUE(at.inside);
  EXPECT_EQ(at.entry.cells, 12);
  EXPECT_EQ(at.entry.frames, 28);
  EXPECT_GE(at.margin, 0);
  EXPECT_LE(at.entry.exceeding, static_cast<int>(std::floor(kFalseSelectionRate * at.entry.replicas)));
  // Run C's size: 83 slices, ~800 frames.
  const CalibratedMargin far = calibrated_margin(83, 800, 0.14);
  EXPECT_FALSE(far.inside);
  EXPECT_NE(far.source.find("outside the calibrated range"), std::string::npos);
  for (int cells : {12, 24})
    for (int frames : {28, 56}) EXPECT_LE(calibrated_margin(cells, frames, 0.14).margin, far.margin);
}

}  // namespace
}  // namespace drumseg::coupling
