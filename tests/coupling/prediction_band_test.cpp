// Prediction bands: the joint covariance they draw from, and their calibration on a truth whose
// narrowest band is squeezed out long after the fitted data end (predict_fit_test's five bands),
// observed with run B's counting noise correlated from frame to frame as in run C.
#include "coupling/fit.hpp"
#include "coupling/prediction_band.hpp"
#include "fields/noise_floor.hpp"
#include "synthetic.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace drumseg::coupling {
namespace {

TEST(JointCovariance, IsTheInverseNormalMatrixAndItsParameterBlockTheProfiledOne) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  const std::size_t n = 200, nx = 6, k = 2;
  std::vector<std::vector<double>> j(nx, std::vector<double>(n));
  Eigen::MatrixXd m(n, nx);
  for (std::size_t c = 0; c < nx; ++c)
    for (std::size_t r = 0; r < n; ++r) m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = j[c][r] = g(rng) * (1.0 + c);
  const double s2 = 2.5;
  const std::vector<double> joint = joint_covariance(j, s2);
  const Eigen::MatrixXd direct = s2 * (m.transpose() * m).inverse();
  for (std::size_t r = 0; r < nx; ++r)
    for (std::size_t c = 0; c < nx; ++c)
      EXPECT_NEAR(joint[r * nx + c], direct(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)), 1e-10 * std::abs(direct(0, 0)));
  // The inverse's parameter block is the inverse of the Schur complement (block inversion).
  const std::vector<double> profiled = profiled_covariance(j, k, s2);
  for (std::size_t r = 0; r < k; ++r)
    for (std::size_t c = 0; c < k; ++c) EXPECT_NEAR(joint[r * nx + c], profiled[r * k + c], 1e-10 * std::abs(profiled[0]));
}

TEST(JointCovariance, GivesAFlatDirectionNoVariance) {
  // Column 2 is column 1: their difference is unseen and gets no variance from the pseudo-inverse;
  // their sum has the variance of the one-column design [j0, j1].
  const std::size_t n = 50;
  std::vector<std::vector<double>> j(3, std::vector<double>(n));
  Eigen::MatrixXd reduced(n, 2);
  for (std::size_t r = 0; r < n; ++r) {
    j[0][r] = std::sin(0.3 * r);
    j[1][r] = j[2][r] = std::cos(0.7 * r) + 0.2;
    reduced(static_cast<Eigen::Index>(r), 0) = j[0][r];
    reduced(static_cast<Eigen::Index>(r), 1) = j[1][r];
  }
  const std::vector<double> c = joint_covariance(j, 1.0);
  const Eigen::MatrixXd inv = (reduced.transpose() * reduced).inverse();
  EXPECT_NEAR(c[4] - 2 * c[5] + c[8], 0.0, 1e-9 * inv(1, 1));
  EXPECT_NEAR(c[4] + 2 * c[5] + c[8], inv(1, 1), 1e-9 * inv(1, 1));
  EXPECT_NEAR(c[0], inv(0, 0), 1e-9 * inv(0, 0));
}

struct Calibration {
  Observations obs;
  fields::RunFields data;
  FitRecord fit;
};

// The five-band Cahn-Hilliard truth of predict_fit_test over 300 rotations with counting noise, its
// first 14 rotations fitted, and the observations as a DEM run's slice counts.
Calibration calibration() {
  testing::Truth t = testing::five_band_truth();
  t.until = 300;
  t.interval = 1;
  t.slice_volume = testing::kRunBSliceVolume;
  t.correlation = testing::kRunCFrameCorrelation;
  t.with_second_field = false;
  Calibration c;
  c.obs = testing::synthetic(t, 1);
  FitOptions o;
  o.model = t.model;
  o.from = 0;
  o.to = 14;
  o.holdout_to = 14;
  o.profile = false;
  o.start = {{"D0", 1.6}, {"xi", 0.7}, {"eta", 0.0}};
  c.fit = fit(c.obs, o);
  fields::SpaceTimeField small, large;
  small.length = t.length;
  for (int i = 0; i < t.cells; ++i) small.z.push_back((i + 0.5) * t.length / t.cells);
  small.rotations = c.obs.rotations;
  large = small;
  for (std::size_t e = 0; e < c.obs.small.values.size(); ++e) {
    const double v = c.obs.small.volume[e], cs = std::clamp(c.obs.small.values[e], 0.0, 1.0);
    small.values.push_back(std::round(cs * v));
    large.values.push_back(std::round((1 - cs) * v / c.obs.small.volume_ratio));
  }
  c.data.small = small;
  c.data.noise = fields::mixture_noise(small, large, 1, c.obs.small.volume_ratio);
  return c;
}

TEST(PredictionBand, CoversTheTruthsMergingAndSegregationAndAnOverconfidentOneDoesNot) {
  const Calibration c = calibration();
  ASSERT_TRUE(c.fit.converged);
  BandSettings s;
  s.draws = 100;
  const PredictionBand band = prediction_band(c.fit, c.obs, c.data, {}, s);
  EXPECT_EQ(band.failed, 0);
  const BandCoverage cov = band_coverage(band, c.data);
  ASSERT_GT(cov.frames, 250u);
  ASSERT_FALSE(std::isnan(cov.merging.rotations)) << "the observed truth should merge after rotation 14";
  // 14 rotations of data leave the merging's time wide open (measured: 100 to beyond 300, the truth
  // at 247), but not its place.
  EXPECT_TRUE(cov.merging_covered) << "observed merging at " << cov.merging.rotations << ", band [" << band.merging_low
                                   << ", " << band.merging_high << "]";
  EXPECT_TRUE(cov.side_agrees);
  const double delta = static_cast<double>(cov.delta_inside) / cov.frames;
  const double count = static_cast<double>(cov.count_inside) / cov.frames;
  // Nominal 0.9 per frame. The frames' noise is nearly independent (rho 0.33), so over ~290 frames
  // the noise alone keeps the fraction within a few hundredths of it; the fitted trajectory's own
  // error is shared by all frames and may shift it further: 0.75 allows that (measured 0.94 and 1).
  EXPECT_GT(delta, 0.75) << cov.delta_inside << " of " << cov.frames;
  EXPECT_GT(count, 0.75) << cov.count_inside << " of " << cov.frames;

  // The same band from a covariance 1e4 times too small (the fit's error bars 100 times too
  // narrow): its merging interval misses the truth (measured 178 to 191) and Delta_seg leaves
  // it in half the frames (measured 0.48).
  FitRecord sure = c.fit;
  for (double& v : sure.x_covariance) v *= 1e-4;
  const PredictionBand narrow = prediction_band(sure, c.obs, c.data, {}, s);
  const BandCoverage overconfident = band_coverage(narrow, c.data);
  EXPECT_FALSE(overconfident.merging_covered) << "[" << narrow.merging_low << ", " << narrow.merging_high << "]";
  EXPECT_LT(static_cast<double>(overconfident.delta_inside) / overconfident.frames, 0.65);
}

TEST(PredictionBand, RefusesARecordWithoutItsCovarianceAndBadSettings) {
  const Calibration c = calibration();
  FitRecord old = c.fit;
  old.x_covariance.clear();
  EXPECT_THROW(prediction_band(old, c.obs, c.data, {}, {}), std::invalid_argument);
  BandSettings s;
  s.draws = 1;
  EXPECT_THROW(prediction_band(c.fit, c.obs, c.data, {}, s), std::invalid_argument);
  s.draws = 10;
  s.level = 1;
  EXPECT_THROW(prediction_band(c.fit, c.obs, c.data, {}, s), std::invalid_argument);
  // Another run checked against the band must have its frames and slices.
  s.level = 0.9;
  const PredictionBand band = prediction_band(c.fit, c.obs, c.data, {}, s);
  fields::RunFields shifted = c.data;
  for (double& r : shifted.small.rotations) r += 0.5;
  EXPECT_THROW(band_coverage(band, shifted), std::invalid_argument);
  fields::RunFields narrower = c.data;
  narrower.small = fields::frames_between(c.data.small, 0, 300);
  narrower.small.z.pop_back();
  EXPECT_THROW(band_coverage(band, narrower), std::invalid_argument);
}

}  // namespace
}  // namespace drumseg::coupling
