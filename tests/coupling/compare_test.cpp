// The particle-vs-continuum table on a synthetic run with known events (fields/synthetic_run.hpp):
// the middle S-band vanishes at rotation 15 (the two L-bands merge), the L-bands' core fraction
// falls linearly from 0.8 to 0.2 over 30 rotations (below the threshold 0.5 after rotation 15),
// and the outer S-bands' widths oscillate with a period of 2.5 rotations.
#include "coupling/compare.hpp"

#include "continuum/model_file.hpp"
#include "coupling/predict.hpp"
#include "fields/synthetic_run.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>

#include <unistd.h>

namespace drumseg::coupling {
namespace {

namespace fs = std::filesystem;

const CompareRow& row(const CompareTable& t, const std::string& prefix) {
  for (const auto& r : t.rows)
    if (r.quantity.rfind(prefix, 0) == 0) return r;
  throw std::runtime_error("no row " + prefix);
}

class Compare : public ::testing::Test {
protected:
  void SetUp() override {
    path_ = fs::temp_directory_path() / ("drumseg-compare-" + std::to_string(::getpid()) + ".h5");
    fields::SyntheticRun s;
    s.slices = 200;  // the middle S-band starts 20 slices wide
    s.snapshot_interval = 0;
    fields::write_synthetic_run(path_.string(), s);
  }
  void TearDown() override { fs::remove(path_); }
  fs::path path_;
};

TEST_F(Compare, TheParticleColumnGivesTheSyntheticRunsKnownValues) {
  const fields::h5::File run = fields::h5::File::open(path_.string(), fields::h5::File::Mode::read_only);
  const CompareTable t = compare_run(run);
  ASSERT_EQ(t.columns.size(), 1u);
  // One merging. The middle band (20 slices at rotation 0, shrinking linearly to none at 15) is
  // absorbed once it no longer stands out from a random mixture's counts: its slices hold 21 small
  // grains over the mean against a random mixture's sd of 8.1, a significance of 2.6 sqrt(w) for w
  // slices, and the run found on the 3-slice average takes in parts of its neighbours, so it falls
  // below a continuing band's threshold 3 at 2 to 3 slices wide: rotations 12.75 to 13.5 (the
  // 3-frame smoothing moves it by one frame, 0.1 rotation, either way).
  const Cell& merge = row(t, "merging").cells[0];
  ASSERT_TRUE(merge.available);
  ASSERT_EQ(merge.numbers.size(), 1u) << merge.text;
  EXPECT_GE(merge.numbers[0], 12.75 - 0.1);
  EXPECT_LE(merge.numbers[0], 15.0 + 0.1);
  // Core loss: the core fraction 0.8 - 0.02 r reaches the threshold 0.5 at rotation 15. The
  // band's mean takes in its edge slices, richer in small grains (about 2 of 70 slices at up to
  // +0.3, +0.01 in the mean, 0.5 rotation later), and the core counts are whole grains
  // (steps of 0.006 in the fraction, 0.3 rotation): loss within [15, 16].
  const Cell& core = row(t, "radial-core loss").cells[0];
  ASSERT_TRUE(core.available) << core.text;
  EXPECT_GE(core.numbers[0], 15.0);
  EXPECT_LE(core.numbers[0], 16.0);
  // After the merging: S L S.
  EXPECT_EQ(row(t, "final band count").cells[0].numbers.at(0), 3.0);
  // The period 2.5 sits on a frequency bin of the 30-rotation window (bin 12 of 1/30 per
  // rotation); a one-bin error would give 2.31 or 2.73.
  const Cell& period = row(t, "oscillation period").cells[0];
  ASSERT_TRUE(period.available) << period.text;
  EXPECT_NEAR(period.numbers[0], 2.5, 0.15);
  // N last changes at the merging; the oscillating widths move Delta_seg by less than the
  // plateau tolerance (0.05), so coarsening arrests at the merging's frame, before rotation 15.1.
  const Cell& arrest = row(t, "coarsening arrest").cells[0];
  ASSERT_TRUE(arrest.available) << arrest.text;
  EXPECT_GE(arrest.numbers[0], merge.numbers[0]);
  EXPECT_LE(arrest.numbers[0], 15.0 + 0.1);
}

// Birth needs both: Delta_seg at half its final value (frame 2 here) and a band standing out from
// the noise (from frame 4); a bed in which no band ever stands out has no birth.
TEST(BandBirth, WaitsForABandThatStandsOutAndIsNoneWithout) {
  FieldAnalysis a;
  a.segregation.total = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  a.coarsening.count = {0, 0, 0, 0, 3, 3};
  EXPECT_EQ(birth_frame(a), std::optional<std::size_t>(4));
  a.coarsening.count = {3, 3, 3, 3, 3, 3};
  EXPECT_EQ(birth_frame(a), std::optional<std::size_t>(2));
  a.coarsening.count.assign(6, 0);
  EXPECT_FALSE(birth_frame(a).has_value());
}

TEST_F(Compare, AContinuumColumnPerPredictionWithReasonsForWhatItLacks) {
  // A Cahn-Hilliard prediction on the drum's length, from a banded state, with no fitted field.
  const auto file = continuum::read_model_file(std::string(DRUMSEG_SOURCE_DIR) + "/examples/continuum/cahn_hilliard.toml",
                                               {"grid.cells=64", "drum.length=0.4", "xi=0.02", "D0=4e-4"});
  auto model = file.make_model();
  const auto traj = continuum::solve(*model, continuum::initial_state(file, *model), 0.0, {30.0}, file.solver);
  FitRecord fit;
  fit.model = "cahn_hilliard";
  fit.cells = 64;
  fit.length = 0.4;
  fit.parameters = file.parameters;
  fit.end_state = traj.y.back();
  fit.end_state_rotations = 30;
  fit.rotations = {0};
  PredictionSchedule s{30, 0.1, 2000, 64, 64};
  const Prediction p = predict(fit, prediction_times(s), 0.5);
  {
    fields::h5::File run = fields::h5::File::open(path_.string(), fields::h5::File::Mode::read_write);
    write_fit(run, fit);
    write_prediction(run, p, 2.0);
  }
  const fields::h5::File run = fields::h5::File::open(path_.string(), fields::h5::File::Mode::read_only);
  const CompareTable t = compare_run(run);
  ASSERT_EQ(t.columns, (std::vector<std::string>{"particle (DEM)", "cahn_hilliard"}));
  const Cell& core = row(t, "radial-core loss").cells[1];
  EXPECT_FALSE(core.available);
  EXPECT_EQ(core.text, "n/a (the model has no core field)");
  EXPECT_EQ(row(t, "band birth").cells[1].text, "n/a (the fit record of cahn_hilliard holds no fitted field)");
  EXPECT_EQ(row(t, "final band count").cells[1].numbers.at(0), static_cast<double>(p.band_count.back()));
  EXPECT_EQ(row(t, "rotations covered").cells[1].numbers, (std::vector<double>{30, 2000}));
  // Every cell is a number or says why not.
  for (const auto& r : t.rows)
    for (const auto& c : r.cells) EXPECT_TRUE(c.available || c.text.rfind("n/a (", 0) == 0) << r.quantity << ": " << c.text;
  EXPECT_NE(t.json().find("\"columns\": [\"particle (DEM)\", \"cahn_hilliard\"]"), std::string::npos);
}

}  // namespace
}  // namespace drumseg::coupling
