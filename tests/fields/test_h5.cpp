#include "fields/h5.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace drumseg::fields::h5 {
namespace {

namespace fs = std::filesystem;

class H5Test : public ::testing::Test {
protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("drumseg-h5-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

template <class T> std::vector<T> sample(std::size_t n) {
  std::vector<T> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<T>(3 * i + 1);
  return v;
}

template <class T> void expect_round_trip(File& f, const std::string& path) {
  const std::vector<T> flat = sample<T>(5);
  f.write(path + "/flat", flat);
  EXPECT_EQ(f.read<T>(path + "/flat"), flat);
  EXPECT_EQ(f.dims(path + "/flat"), (std::vector<hsize_t>{5}));

  const std::vector<T> grid = sample<T>(24);
  f.write(path + "/grid", grid, {2, 3, 4});
  EXPECT_EQ(f.read<T>(path + "/grid"), grid);
  EXPECT_EQ(f.dims(path + "/grid"), (std::vector<hsize_t>{2, 3, 4}));

  f.write(path + "/empty", std::vector<T>{});
  EXPECT_TRUE(f.read<T>(path + "/empty").empty());
  EXPECT_EQ(f.dims(path + "/empty"), (std::vector<hsize_t>{0}));
}

TEST_F(H5Test, RoundTripsEveryTypeAndShape) {
  {
    File f = File::create(file("types.h5"));
    expect_round_trip<double>(f, "/d");
    expect_round_trip<float>(f, "/f");
    expect_round_trip<std::int32_t>(f, "/i32");
    expect_round_trip<std::int64_t>(f, "/i64");
    expect_round_trip<std::uint8_t>(f, "/u8");
    expect_round_trip<std::uint64_t>(f, "/u64");
    f.write("/extremes/i64", std::vector<std::int64_t>{std::numeric_limits<std::int64_t>::min(),
                                                       std::numeric_limits<std::int64_t>::max()});
    f.write("/extremes/u64", std::vector<std::uint64_t>{std::numeric_limits<std::uint64_t>::max()});
    f.write("/extremes/d", std::vector<double>{0.1, -1e300, 5e-324});
  }
  File f = File::open(file("types.h5"), File::Mode::read_only);
  EXPECT_EQ(f.read<double>("/d/grid"), sample<double>(24));
  EXPECT_EQ(f.read<std::uint8_t>("/u8/flat"), sample<std::uint8_t>(5));
  EXPECT_EQ(f.read<std::int64_t>("/extremes/i64"),
            (std::vector<std::int64_t>{std::numeric_limits<std::int64_t>::min(),
                                       std::numeric_limits<std::int64_t>::max()}));
  EXPECT_EQ(f.read<std::uint64_t>("/extremes/u64"),
            std::vector<std::uint64_t>{std::numeric_limits<std::uint64_t>::max()});
  EXPECT_EQ(f.read<double>("/extremes/d"), (std::vector<double>{0.1, -1e300, 5e-324}));
}

TEST_F(H5Test, ReadConvertsBetweenTypes) {
  File f = File::create(file("convert.h5"));
  f.write("/ints", std::vector<std::int32_t>{1, -2, 300}, {3, 1});
  EXPECT_EQ(f.read<double>("/ints"), (std::vector<double>{1.0, -2.0, 300.0}));
  f.write("/halves", std::vector<double>{0.5, 2.25});
  EXPECT_EQ(f.read<float>("/halves"), (std::vector<float>{0.5f, 2.25f}));
}

TEST_F(H5Test, WriteRejectsDimsThatDoNotMatchTheData) {
  File f = File::create(file("dims.h5"));
  EXPECT_THROW(f.write("/x", std::vector<double>{1, 2, 3}, {2, 2}), Error);
}

TEST_F(H5Test, AttributesOfTheThreeKinds) {
  {
    File f = File::create(file("attrs.h5"));
    f.create_group("/run/params");
    f.set_attr("/run/params", "dt", 1.25e-5);
    f.set_attr("/run/params", "steps", std::int64_t{-9000000000});
    f.set_attr("/run/params", "name", std::string("drum \xc3\xa9t\xc3\xa9"));
    f.set_attr("/", "version", std::string("0.1.0"));
    f.write("/run/data", std::vector<double>{1, 2});
    f.set_attr("/run/data", "unit", std::string("m"));
    // Replacing changes value and even type.
    f.set_attr("/run/params", "dt", 2.5e-5);
    f.set_attr("/run/params", "steps", std::string("many"));
    f.set_attr("/run/params", "steps", std::int64_t{42});
    f.set_attr("/run/params", "empty", std::string());
  }
  File f = File::open(file("attrs.h5"), File::Mode::read_only);
  EXPECT_EQ(f.attr_double("/run/params", "dt"), 2.5e-5);
  EXPECT_EQ(f.attr_int("/run/params", "steps"), 42);
  EXPECT_EQ(f.attr_double("/run/params", "steps"), 42.0);  // HDF5 converts integer to double
  EXPECT_EQ(f.attr_string("/run/params", "name"), "drum \xc3\xa9t\xc3\xa9");
  EXPECT_EQ(f.attr_string("/run/params", "empty"), "");
  EXPECT_EQ(f.attr_string("/", "version"), "0.1.0");
  EXPECT_EQ(f.attr_string("/run/data", "unit"), "m");
  EXPECT_TRUE(f.has_attr("/run/params", "dt"));
  EXPECT_FALSE(f.has_attr("/run/params", "missing"));
  EXPECT_THROW(f.attr_double("/run/params", "missing"), Error);
  EXPECT_THROW(f.attr_string("/run/params", "dt"), Error);
  EXPECT_THROW(f.has_attr("/nowhere", "dt"), Error);
}

TEST_F(H5Test, StringDatasets) {
  const std::string toml = "[drum]\nradius = 0.05  # m\nname = \"\xe2\x88\x85\"\n";
  {
    File f = File::create(file("strings.h5"));
    f.write_string("/config/toml", toml);
    f.write_string("/config/empty", "");
    f.write_string("/config/toml", toml + "more = 1\n");  // overwrite
  }
  File f = File::open(file("strings.h5"), File::Mode::read_only);
  EXPECT_EQ(f.read_string("/config/toml"), toml + "more = 1\n");
  EXPECT_EQ(f.read_string("/config/empty"), "");
  EXPECT_TRUE(f.dims("/config/toml").empty());  // scalar
  EXPECT_THROW(f.read<double>("/config/toml"), Error);
}

TEST_F(H5Test, AppendableSeriesAndRows) {
  {
    File f = File::create(file("append.h5"));
    f.create_appendable<double>("/series/time", 1);
    f.create_appendable<std::int32_t>("/fields/n_small", 4, 2);
    EXPECT_EQ(f.rows("/series/time"), 0u);
    EXPECT_EQ(f.dims("/series/time"), (std::vector<hsize_t>{0}));
    EXPECT_EQ(f.dims("/fields/n_small"), (std::vector<hsize_t>{0, 4}));
    for (int r = 0; r < 5; ++r) {
      const double t = 0.5 * r;
      f.append_row("/series/time", &t, 1);
      f.append_row("/fields/n_small", std::vector<std::int32_t>{r, r + 1, r + 2, r + 3});
    }
    EXPECT_EQ(f.rows("/series/time"), 5u);
    EXPECT_EQ(f.rows("/fields/n_small"), 5u);
    EXPECT_THROW(f.append_row("/fields/n_small", std::vector<std::int32_t>{1, 2, 3}), Error);
    EXPECT_THROW(f.append_row("/series/time", std::vector<double>{1, 2}), Error);

    f.truncate_rows("/fields/n_small", 3);
    f.truncate_rows("/series/time", 2);
    EXPECT_THROW(f.truncate_rows("/series/time", 3), Error);
    EXPECT_EQ(f.rows("/fields/n_small"), 3u);
    // Appending after a truncation continues at the new end.
    f.append_row("/fields/n_small", std::vector<std::int32_t>{7, 7, 7, 7});
    f.flush();
  }
  File f = File::open(file("append.h5"), File::Mode::read_only);
  EXPECT_EQ(f.read<double>("/series/time"), (std::vector<double>{0.0, 0.5}));
  EXPECT_EQ(f.dims("/fields/n_small"), (std::vector<hsize_t>{4, 4}));
  EXPECT_EQ(f.read<std::int32_t>("/fields/n_small"),
            (std::vector<std::int32_t>{0, 1, 2, 3, 1, 2, 3, 4, 2, 3, 4, 5, 7, 7, 7, 7}));
}

TEST_F(H5Test, AppendableOfEveryType) {
  File f = File::create(file("append_types.h5"));
  f.create_appendable<float>("/f", 2);
  f.create_appendable<std::int64_t>("/i64", 2);
  f.create_appendable<std::uint8_t>("/u8", 3);
  f.create_appendable<std::uint64_t>("/u64", 1);
  f.append_row("/f", std::vector<float>{1.5f, -2.5f});
  f.append_row("/i64", std::vector<std::int64_t>{-1, 1LL << 40});
  f.append_row("/u8", std::vector<std::uint8_t>{0, 128, 255});
  f.append_row("/u64", std::vector<std::uint64_t>{1ULL << 63});
  EXPECT_EQ(f.read<float>("/f"), (std::vector<float>{1.5f, -2.5f}));
  EXPECT_EQ(f.read<std::int64_t>("/i64"), (std::vector<std::int64_t>{-1, 1LL << 40}));
  EXPECT_EQ(f.read<std::uint8_t>("/u8"), (std::vector<std::uint8_t>{0, 128, 255}));
  EXPECT_EQ(f.read<std::uint64_t>("/u64"), std::vector<std::uint64_t>{1ULL << 63});
  EXPECT_THROW(f.create_appendable<double>("/zero", 0), Error);
}

TEST_F(H5Test, ReadWriteReopenAndOverwrite) {
  File::create(file("rw.h5")).write("/a/b", std::vector<double>{1, 2, 3});
  {
    File f = File::open(file("rw.h5"), File::Mode::read_write);
    f.write("/a/b", std::vector<std::int32_t>{4, 5}, {1, 2});  // other type and shape
    f.write("/a/c", std::vector<double>{6});
  }
  File f = File::open(file("rw.h5"), File::Mode::read_only);
  EXPECT_EQ(f.read<std::int32_t>("/a/b"), (std::vector<std::int32_t>{4, 5}));
  EXPECT_EQ(f.dims("/a/b"), (std::vector<hsize_t>{1, 2}));
  EXPECT_THROW(f.write("/a/d", std::vector<double>{1}), Error);  // read-only
  f.close();
  f.close();  // closing twice is harmless
}

TEST_F(H5Test, ExistsChildrenRemove) {
  File f = File::create(file("tree.h5"));
  f.write("/g/zeta", std::vector<double>{1});
  f.write("/g/alpha", std::vector<double>{1});
  f.create_group("/g/mid/deep/er");
  f.create_group("/g/mid");  // already there: no error
  EXPECT_TRUE(f.exists("/"));
  EXPECT_TRUE(f.exists("/g"));
  EXPECT_TRUE(f.exists("/g/mid/deep/er"));
  EXPECT_TRUE(f.exists("/g/alpha"));
  EXPECT_FALSE(f.exists("/h"));
  EXPECT_FALSE(f.exists("/h/i/j"));
  EXPECT_FALSE(f.exists("/g/alpha/inside"));  // a dataset has no children
  EXPECT_EQ(f.children("/g"), (std::vector<std::string>{"alpha", "mid", "zeta"}));
  EXPECT_EQ(f.children("/"), std::vector<std::string>{"g"});
  EXPECT_TRUE(f.children("/g/mid/deep/er").empty());

  f.remove("/g/alpha");
  f.remove("/g/mid");
  f.remove("/g/not-there");  // removing nothing is fine
  EXPECT_FALSE(f.exists("/g/alpha"));
  EXPECT_FALSE(f.exists("/g/mid/deep"));
  EXPECT_EQ(f.children("/g"), std::vector<std::string>{"zeta"});
  EXPECT_THROW(f.children("/nope"), Error);
}

TEST_F(H5Test, MissingFileThrowsNamingIt) {
  const std::string path = file("does-not-exist.h5");
  try {
    File::open(path, File::Mode::read_only);
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_THROW(File::create(file("no-such-dir/x.h5")), Error);
}

TEST_F(H5Test, NonHdf5FileThrowsNamingIt) {
  const std::string path = file("plain.txt");
  std::ofstream(path) << "this is not HDF5\n";
  try {
    File::open(path, File::Mode::read_only);
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST_F(H5Test, MissingDatasetThrowsNamingFileAndObject) {
  const std::string path = file("run.h5");
  File f = File::create(path);
  f.create_group("/fields");
  try {
    (void)f.read<double>("/fields/n_small");
    FAIL() << "no exception";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("/fields/n_small"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  EXPECT_THROW(f.rows("/fields/missing"), Error);
  EXPECT_THROW(f.append_row("/fields/missing", std::vector<double>{1}), Error);
  EXPECT_THROW(f.read_string("/fields/missing"), Error);
  EXPECT_THROW(f.set_attr("/fields/missing", "x", 1.0), Error);
}

// A run killed between frames must leave a file that opens and holds every flushed row,
// even with appended but unflushed rows pending in the writer's caches. The kill lands
// outside H5Fflush on purpose: HDF5 1.10 without SWMR gives no guarantee for a kill in the
// middle of a flush (a rewritten compressed chunk may land on the space it replaces).
TEST_F(H5Test, FileSurvivesSigkillWhileAppending) {
  const std::string path = file("killed.h5");
  constexpr hsize_t width = 16;
  constexpr int flushed_rows = 40;
  constexpr int unflushed_rows = 5;
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);

  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipe_fds[0]);
    try {
      File f = File::create(path);
      f.set_attr("/", "state", std::string("running"));
      f.create_appendable<double>("/fields/c", width, 8);
      f.create_appendable<std::int64_t>("/series/step", 1);
      for (std::int64_t r = 0; r < flushed_rows + unflushed_rows; ++r) {
        std::vector<double> row(width);
        for (hsize_t j = 0; j < width; ++j) row[j] = static_cast<double>(r) * 1000 + static_cast<double>(j);
        f.append_row("/fields/c", row);
        f.append_row("/series/step", &r, 1);
        if (r < flushed_rows) f.flush();
      }
      const int ready = 1;
      if (::write(pipe_fds[1], &ready, sizeof ready) != sizeof ready) ::_exit(2);
      for (;;) ::pause();
    } catch (...) {
      ::_exit(3);
    }
  }
  ::close(pipe_fds[1]);
  // Kills and reaps the child on every way out, so a failed assertion leaves no writer behind.
  struct Reaper {
    pid_t pid;
    int status = 0;
    bool reaped = false;
    void reap() {
      ::kill(pid, SIGKILL);
      reaped = ::waitpid(pid, &status, 0) == pid;
    }
    ~Reaper() {
      if (!reaped) reap();
    }
  } reaper{child};
  int ready = 0;
  ASSERT_EQ(::read(pipe_fds[0], &ready, sizeof ready), static_cast<ssize_t>(sizeof ready))
      << "child failed before being killed";
  reaper.reap();
  ::close(pipe_fds[0]);
  ASSERT_TRUE(reaper.reaped);
  ASSERT_TRUE(WIFSIGNALED(reaper.status) && WTERMSIG(reaper.status) == SIGKILL);

  File f = File::open(path, File::Mode::read_only);
  EXPECT_EQ(f.attr_string("/", "state"), "running");
  const hsize_t rows = f.rows("/fields/c");
  ASSERT_GE(rows, static_cast<hsize_t>(flushed_rows));
  const std::vector<double> c = f.read<double>("/fields/c");
  ASSERT_EQ(c.size(), rows * width);
  for (hsize_t r = 0; r < static_cast<hsize_t>(flushed_rows); ++r)
    for (hsize_t j = 0; j < width; ++j)
      ASSERT_EQ(c[r * width + j], static_cast<double>(r) * 1000 + static_cast<double>(j));
  const std::vector<std::int64_t> steps = f.read<std::int64_t>("/series/step");
  ASSERT_GE(steps.size(), static_cast<std::size_t>(flushed_rows));
  for (int r = 0; r < flushed_rows; ++r) ASSERT_EQ(steps[r], r);
}

}  // namespace
}  // namespace drumseg::fields::h5
