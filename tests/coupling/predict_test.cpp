// Prediction from a fit record: the record is made here from the first part of a long model run
// (the true parameters, the end state the solver reached there), and the prediction must give
// the band count of the rest of that run.
#include "coupling/predict.hpp"

#include "continuum/model_file.hpp"
#include "fields/bands.hpp"
#include "fields/segregation_series.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <unistd.h>

namespace drumseg::coupling {
namespace {

namespace fs = std::filesystem;

// Core-mediated coarsening with parameters away from the defaults (so a prediction that ignored
// the record's parameters would differ) and a core that breaks at rotation 1500, after the
// record's end at 200: the erosion law a(t) reads the absolute time, so the prediction must also
// start its clock at the record's time.
continuum::ModelFile model_file() {
  return continuum::read_model_file(std::string(DRUMSEG_SOURCE_DIR) + "/examples/continuum/core_mediated_arrest.toml",
                                    {"grid.cells=128", "drum.length=64", "chi=0.8", "core_lifetime=1500",
                                     "exchange_rate=0.5", "initial.seed=3"});
}

struct LongRun {
  continuum::ModelFile file;
  continuum::Trajectory trajectory;
  fields::SpaceTimeField c;
};

LongRun long_run(const std::vector<double>& times) {
  LongRun r{model_file(), {}, {}};
  auto model = r.file.make_model();
  r.trajectory = continuum::solve(*model, continuum::initial_state(r.file, *model), 0.0, times, r.file.solver);
  r.c.length = r.file.grid.length;
  for (int i = 0; i < r.file.grid.cells; ++i) r.c.z.push_back(r.file.grid.centre(i));
  std::vector<double> row(r.file.grid.cells);
  for (std::size_t k = 0; k < r.trajectory.times.size(); ++k) {
    r.c.rotations.push_back(r.trajectory.times[k]);
    model->output_field(0, r.trajectory.times[k], r.trajectory.y[k].data(), row.data());
    r.c.values.insert(r.c.values.end(), row.begin(), row.end());
  }
  return r;
}

FitRecord record_at(const LongRun& r, std::size_t frame) {
  FitRecord fit;
  fit.model = r.file.model;
  fit.cells = r.file.grid.cells;
  fit.length = r.file.grid.length;
  fit.parameters = r.file.parameters;
  fit.end_state = r.trajectory.y[frame];
  fit.end_state_rotations = r.trajectory.times[frame];
  return fit;
}

TEST(Predict, ContinuesALongRunFromItsStateAtTheRecordsEnd) {
  std::vector<double> times;
  for (double t = 20; t <= 4000; t += 20) times.push_back(t);
  const LongRun r = long_run(times);
  const std::size_t split = 10;  // rotation 200
  ASSERT_DOUBLE_EQ(r.trajectory.times[split], 200.0);
  const FitRecord fit = record_at(r, split);
  const std::vector<double> rest(r.trajectory.times.begin() + split + 1, r.trajectory.times.end());
  const Prediction p = predict(fit, rest, 0.5);
  ASSERT_EQ(p.fields.small.n_t(), rest.size() + 1);
  ASSERT_TRUE(p.fields.core.has_value());

  // The band count of the run's remaining frames, by the same analysis.
  const fields::SpaceTimeField tail = fields::frames_between(r.c, 200, 4000);
  const auto bands = fields::detect_band_frames(tail, fields::BandOptions{});
  const auto reference = fields::coarsening(bands, tail.rotations, fields::segregation_series(tail).total);
  ASSERT_EQ(reference.count.size(), p.band_count.size());
  // The prediction restarts CVODE from the same state with the same tolerances (rtol 1e-6), so
  // the two trajectories differ by the solver's error, far below a band's contrast. A band
  // count can then differ only where a band is at the detection threshold, i.e. at a frame
  // next to a change of the reference count; nowhere else.
  int changes = 0, mismatches = 0;
  for (std::size_t k = 0; k < p.band_count.size(); ++k) {
    const bool near_change = (k > 0 && reference.count[k] != reference.count[k - 1]) ||
                             (k + 1 < p.band_count.size() && reference.count[k + 1] != reference.count[k]);
    changes += k > 0 && reference.count[k] != reference.count[k - 1];
    if (p.band_count[k] != reference.count[k]) {
      ++mismatches;
      EXPECT_TRUE(near_change) << "band count " << p.band_count[k] << " vs " << reference.count[k] << " at rotation "
                               << tail.rotations[k];
    }
  }
  EXPECT_GE(changes, 2) << "the reference should still coarsen after rotation 200";
  EXPECT_LE(mismatches, changes);
  // Coarsening stops after the core is gone (rotation 1500; the last merging follows at ~2000):
  // the arrest of the prediction and of the reference agree to one frame (20 rotations).
  EXPECT_TRUE(p.coarsening.arrested);
  EXPECT_NEAR(p.coarsening.arrest_rotations, reference.arrest_rotations, 20.0 + 1e-9);
  EXPECT_GE(p.coarsening.arrest_rotations, 1500.0);
  // The core field is the model's: present while the core lives, zero after rotation 1500.
  const auto& core = *p.fields.core;
  EXPECT_GT(core.at(0, core.n_z() / 2), 0.0);
  EXPECT_EQ(core.at(core.n_t() - 1, core.n_z() / 2), 0.0);
}

TEST(Predict, RefusesARecordThatDoesNotFitItsModel) {
  const LongRun r = long_run({20, 40});
  FitRecord fit = record_at(r, 2);
  fit.end_state.pop_back();
  EXPECT_THROW(predict(fit, {60, 80}, 0.5), std::invalid_argument);
  fit = record_at(r, 2);
  EXPECT_THROW(predict(fit, {30, 80}, 0.5), std::invalid_argument);  // before the record's end
}

TEST(PredictionTimes, UniformThenGeometricToTheEnd) {
  PredictionSchedule s;
  s.start = 12;
  s.step = 0.05;
  s.until = 10000;
  s.uniform_frames = 100;
  s.geometric_frames = 200;
  const auto t = prediction_times(s);
  ASSERT_EQ(t.size(), 99u + 200u);
  EXPECT_NEAR(t[0], 12.05, 1e-12);
  EXPECT_NEAR(t[98], 12 + 99 * 0.05, 1e-9);
  EXPECT_DOUBLE_EQ(t.back(), 10000.0);
  for (std::size_t k = 1; k < t.size(); ++k) EXPECT_GE(t[k] - t[k - 1], 0.05 - 1e-9);
  // Geometric after the uniform stretch: a constant ratio of successive times.
  const double ratio = t[150] / t[149];
  EXPECT_NEAR(t[250] / t[249], ratio, 1e-9);
  s.until = 11;
  EXPECT_THROW(prediction_times(s), std::invalid_argument);
}

TEST(PredictionTimes, FewerGeometricFramesWhereTheSpanIsShort) {
  PredictionSchedule s;
  s.start = 10;
  s.step = 1;
  s.until = 20;
  s.uniform_frames = 1;
  s.geometric_frames = 100;
  const auto t = prediction_times(s);
  EXPECT_DOUBLE_EQ(t.back(), 20.0);
  for (std::size_t k = 1; k < t.size(); ++k) EXPECT_GE(t[k] - t[k - 1], 1 - 1e-9);
  EXPECT_LE(t.size(), 10u);
}

TEST(Predict, WritesAndReadsThePredictionGroup) {
  const fs::path path = fs::temp_directory_path() / ("drumseg-predict-" + std::to_string(::getpid()) + ".h5");
  const LongRun r = long_run({20, 40, 60});
  const Prediction p = predict(record_at(r, 3), {80, 100, 120, 140, 160}, 0.5);
  {
    fields::h5::File f = fields::h5::File::create(path.string());
    write_prediction(f, p, 2.0);
  }
  const fields::h5::File f = fields::h5::File::open(path.string(), fields::h5::File::Mode::read_only);
  EXPECT_EQ(predicted_models(f), std::vector<std::string>{"core_mediated"});
  std::size_t uniform = 0;
  const fields::RunFields back = read_prediction_fields(f, "core_mediated", &uniform);
  EXPECT_EQ(back.small.values, p.fields.small.values);
  EXPECT_EQ(back.small.rotations, p.fields.small.rotations);
  EXPECT_TRUE(back.core.has_value());
  EXPECT_EQ(uniform, 6u);
  EXPECT_DOUBLE_EQ(f.read<double>("/predictions/core_mediated/t").back(), 320.0);
  EXPECT_EQ(f.read<std::int32_t>("/predictions/core_mediated/band_count").size(), 6u);
  EXPECT_THROW(read_prediction_fields(f, "cahn_hilliard"), std::invalid_argument);
  fs::remove(path);
}

}  // namespace
}  // namespace drumseg::coupling
