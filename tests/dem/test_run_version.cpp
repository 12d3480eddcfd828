// A run file recorded by another run output version is never continued.
#include "dem/run.hpp"
#include "fields/h5.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

using namespace drumseg::dem;

TEST(RunOutputVersion, RecordedAndResumeRefusedAcrossVersions) {
  const auto dir = std::filesystem::temp_directory_path() / "drumseg_run_version_test";
  std::filesystem::create_directories(dir);
  RunOptions o;
  o.scene_path = DRUMSEG_SOURCE_DIR "/tests/scenes/tiny.toml";
  o.overrides = {"time.rotations=0.1", "fill.max_settle_time=0.02"};
  o.output = (dir / "run.h5").string();
  o.overwrite = true;
  o.threads = 1;
  std::ostringstream log;
  run(o, log);
  namespace h5 = drumseg::fields::h5;
  {
    h5::File f = h5::File::open(o.output, h5::File::Mode::read_write);
    EXPECT_EQ(f.attr_int("/scene", "output_version"), run_output_version);
    f.set_attr("/scene", "output_version", run_output_version - 1);
  }
  o.resume = true;
  o.overwrite = false;
  o.overrides = {"time.rotations=0.2", "fill.max_settle_time=0.02"};
  try {
    run(o, log);
    FAIL() << "resumed a run file of another output version";
  } catch (const RunError& e) {
    EXPECT_EQ(e.exit_code(), exit_bad_input);
    EXPECT_NE(std::string(e.what()).find("run output version " + std::to_string(run_output_version - 1)),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}
