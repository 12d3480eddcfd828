#include "fields/segregation_series.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace drumseg::fields {
namespace {

SpaceTimeField field_of(const std::vector<std::vector<double>>& rows) {
  SpaceTimeField f;
  f.length = 1;
  for (std::size_t j = 0; j < rows[0].size(); ++j) f.z.push_back((static_cast<double>(j) + 0.5) / static_cast<double>(rows[0].size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    f.rotations.push_back(static_cast<double>(i));
    f.values.insert(f.values.end(), rows[i].begin(), rows[i].end());
  }
  return f;
}

TEST(SegregationSeries, UniformPureBandsAndSinusoidFrameByFrame) {
  const std::size_t n = 400;  // 2 periods of 100 slices per half period
  std::vector<double> uniform(n, 5.0), bands(n), sine(n);
  for (std::size_t i = 0; i < n; ++i) {
    bands[i] = (i / 50) % 2 == 0 ? 2.0 : 0.0;  // 8 pure bands of equal length: 4 per half
    sine[i] = 1 + 0.4 * std::sin(2 * std::numbers::pi * 2 * (static_cast<double>(i) + 0.5) / n);
  }
  const SegregationSeries s = segregation_series(field_of({uniform, bands, sine}));
  EXPECT_EQ(s.total[0], 0.0);
  EXPECT_DOUBLE_EQ(s.total[1], 1.0);
  EXPECT_DOUBLE_EQ(s.left[1], 1.0);
  EXPECT_DOUBLE_EQ(s.right[1], 1.0);
  // Each half holds one whole period of 1 + A sin: Delta = 2A/pi there too. The midpoint rule on
  // 100 slices per half period errs by about 2A/pi * pi^2/(24 * 100^2) = 1e-5; allow 2e-5.
  const double analytic = 2 * 0.4 / std::numbers::pi;
  EXPECT_NEAR(s.total[2], analytic, 2e-5);
  EXPECT_NEAR(s.left[2], analytic, 2e-5);
  EXPECT_NEAR(s.right[2], analytic, 2e-5);
}

}  // namespace
}  // namespace drumseg::fields
