// Prediction from a real fit: Cahn-Hilliard observations with the DEM demo's noise over the first
// part of a run are fitted, and the fitted record's prediction must give the band count of the
// rest of the noise-free run, whose bands still merge after the data end.
#include "coupling/fit.hpp"
#include "coupling/predict.hpp"
#include "fields/bands.hpp"
#include "fields/coarsening.hpp"
#include "fields/segregation_series.hpp"
#include "synthetic.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace drumseg::coupling {
namespace {

constexpr double kUntil = 600;  // rotations of the rest

TEST(Predict, FromAFitToTheFirstPartPredictsTheRestsBandCount) {
  // The narrowest of five bands is squeezed out by its neighbours long after the data end.
  testing::Truth t = testing::five_band_truth();
  const Observations obs = testing::synthetic(t, 1);
  FitOptions o;
  o.model = t.model;
  o.from = 0;
  o.to = 14;
  o.start = {{"D0", 1.6}, {"xi", 0.7}, {"eta", 0.0}};
  const FitRecord f = fit(obs, o);
  ASSERT_TRUE(f.converged);

  // The truth without noise to rotation 400, frames every 2 rotations after the data's end.
  testing::Truth longer = t;
  longer.until = kUntil;
  longer.noise = longer.noise_other = 0;
  const Observations truth = testing::synthetic(longer, 1);
  std::vector<double> rest;
  for (double r = f.end_state_rotations + 2; r <= kUntil + 1e-9; r += 2) rest.push_back(r);
  const Prediction p = predict(f, rest, 0.5);

  fields::SpaceTimeField c;
  c.length = t.length;
  for (int i = 0; i < t.cells; ++i) c.z.push_back((i + 0.5) * t.length / t.cells);
  for (double r : p.fields.small.rotations) {
    const auto k = static_cast<std::size_t>(std::lround(r / longer.interval)) - 1;
    c.rotations.push_back(r);
    c.values.insert(c.values.end(), truth.small.values.begin() + static_cast<std::ptrdiff_t>(k * t.cells),
                    truth.small.values.begin() + static_cast<std::ptrdiff_t>((k + 1) * t.cells));
  }
  const auto reference = fields::coarsening(fields::detect_band_frames(c, fields::BandOptions{}), c.rotations,
                                            fields::segregation_series(c).total);
  ASSERT_EQ(reference.count.size(), p.band_count.size());
  // The one merging of the rest: when the band count changes, in both pictures.
  const auto changes = [&](const std::vector<int>& n) {
    std::vector<double> at;
    for (std::size_t k = 1; k < n.size(); ++k)
      if (n[k] != n[k - 1]) at.push_back(c.rotations[k]);
    return at;
  };
  const std::vector<double> want = changes(reference.count), got = changes(p.band_count);
  ASSERT_EQ(want.size(), 1u) << "the reference should merge once after the data end";
  ASSERT_EQ(got.size(), want.size());
  EXPECT_EQ(p.band_count.back(), reference.count.back());
  // A merging's time scales as 1 / D0 at a fixed band width in units of xi and through the
  // kinks' interaction exp(-sqrt(2) w / xi) with xi: the fit's 2-stderr intervals (D0 +- 12 %,
  // xi +- 4 % at w ~ 2.5 xi: +- 14 %) give about 18 % in quadrature; 25 % leaves room for reading
  // the time on frames 2 rotations apart.
  EXPECT_NEAR(got[0] / want[0], 1.0, 0.25) << "merging predicted at rotation " << got[0] << ", reference " << want[0];
}

}  // namespace
}  // namespace drumseg::coupling
