#include "coupling/fit_record.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <unistd.h>

namespace drumseg::coupling {
namespace {

namespace fs = std::filesystem;

TEST(FitRecord, RoundTripsThroughARunFile) {
  const fs::path path = fs::temp_directory_path() / ("drumseg-fit-record-" + std::to_string(::getpid()) + ".h5");
  FitRecord fit;
  fit.model = "cahn_hilliard";
  fit.cells = 3;
  fit.length = 0.15;
  fit.parameters = {{"D0", 5e-5}, {"xi", 0.01}, {"eta", 0.5}};
  fit.fitted = {"xi", "D0"};  // not in name order: the index attribute keeps the order
  fit.values = {0.011, 4.5e-5};
  fit.stderrs = {0.001, 2e-6};
  fit.correlation = {1, -0.3, -0.3, 1};
  fit.lower = {0.009, std::nan("")};  // D0 bounded above only
  fit.upper = {0.013, 5e-5};
  fit.status = {"determined", "bounded"};
  fit.interval_method = "profile";
  fit.noise_model = "counts";
  fit.noise_scale = 1.3;
  fit.frame_correlation = 0.6;
  fit.criterion_observations = 6;
  fit.effective_observations = 1.5;
  fit.from_rotations = 2;
  fit.to_rotations = 8;
  fit.holdout_from_rotations = 8;
  fit.holdout_to_rotations = 12;
  fit.observations = 6;
  fit.misfit = 0.02;
  fit.aic = -40.5;
  fit.bic = -41;
  fit.holdout_error = 0.03;
  fit.converged = true;
  fit.iterations = 7;
  fit.rotations = {2, 8};
  fit.observed = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  fit.fitted_field = {0.1, 0.2, 0.3, 0.4, 0.5, 0.7};
  fit.residual = {0, 0, 0, 0, 0, -0.1};
  fit.end_state = {0.2, -0.1, 0.3};
  fit.end_state_rotations = 12;
  fit.fitted_scales = {"log", "linear"};
  fit.x_estimate = {1.0, 2.0, 0.5};
  fit.x_covariance = {1, 0.1, 0, 0.1, 2, 0, 0, 0, 3};
  {
    fields::h5::File f = fields::h5::File::create(path.string());
    write_fit(f, fit);
    fit.misfit = 0.01;  // a second fit of the same model replaces the first
    write_fit(f, fit);
  }
  const fields::h5::File f = fields::h5::File::open(path.string(), fields::h5::File::Mode::read_only);
  EXPECT_EQ(fitted_models(f), std::vector<std::string>{"cahn_hilliard"});
  const FitRecord back = read_fit(f, "cahn_hilliard");
  EXPECT_EQ(back.fitted, fit.fitted);
  EXPECT_EQ(back.values, fit.values);
  EXPECT_EQ(back.stderrs, fit.stderrs);
  EXPECT_EQ(back.correlation, fit.correlation);
  EXPECT_DOUBLE_EQ(back.lower[0], 0.009);
  EXPECT_TRUE(std::isnan(back.lower[1]));
  EXPECT_EQ(back.upper, fit.upper);
  EXPECT_EQ(back.status, fit.status);
  EXPECT_EQ(back.interval_method, "profile");
  EXPECT_EQ(back.noise_model, "counts");
  EXPECT_DOUBLE_EQ(back.noise_scale, 1.3);
  EXPECT_DOUBLE_EQ(back.frame_correlation, 0.6);
  EXPECT_EQ(back.criterion_observations, 6);
  EXPECT_DOUBLE_EQ(back.effective_observations, 1.5);
  // D0 only bounded: no forecast stands on it.
  EXPECT_FALSE(back.dynamics_determined());
  EXPECT_NE(back.undetermined_reason().find("D0 bounded"), std::string::npos) << back.undetermined_reason();
  EXPECT_EQ(back.parameters, fit.parameters);
  EXPECT_DOUBLE_EQ(back.misfit, 0.01);
  EXPECT_EQ(back.observations, 6);
  EXPECT_TRUE(back.converged);
  EXPECT_EQ(back.residual, fit.residual);
  EXPECT_EQ(back.end_state, fit.end_state);
  EXPECT_EQ(back.end_state_rotations, 12);
  EXPECT_EQ(back.fitted_scales, fit.fitted_scales);
  EXPECT_EQ(back.x_estimate, fit.x_estimate);
  EXPECT_EQ(back.x_covariance, fit.x_covariance);
  EXPECT_THROW(read_fit(f, "aranson_tsimring"), std::invalid_argument);
  fs::remove(path);
}

}  // namespace
}  // namespace drumseg::coupling
