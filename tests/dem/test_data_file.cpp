#include "dem/data_file.hpp"
#include "dem/fill.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

namespace drumseg::dem {
namespace {

const char* kScene = R"(
[drum]
radius = 0.03
length = 0.05
[grains]
n_small = 240
n_large = 30
)";

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("drumseg_data_file_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

// The DataFileError message of loading `text` into the scene's engine ("" when it loads).
std::string error_of(const std::string& text) {
  const std::string path = temp_path("bad.data");
  write_text(path, text);
  const Scene scene = parse_scene(kScene, {}, "s.toml");
  Engine engine(engine_config(scene));
  try {
    load_data_grains(engine, read_data_file(path), path, scene);
  } catch (const DataFileError& e) {
    std::filesystem::remove(path);
    return std::string(e.what()).substr(path.size());
  }
  std::filesystem::remove(path);
  return "";
}

const std::string kHeader =
    "title\n\n2 atoms\n2 atom types\n\n-0.03 0.03 xlo xhi\n-0.03 0.03 ylo yhi\n0 0.05 zlo zhi\n\nAtoms\n\n";

TEST(DataFile, RoundTripIsBitwise) {
  const Scene scene = parse_scene(kScene, {}, "s.toml");
  Engine a(engine_config(scene));
  insert_grains(a, scene);
  Particles& p = a.particles();
  // Velocities with full 53-bit mantissas, so that a lost digit would show.
  Random rng(3);
  for (std::size_t i = 0; i < p.size(); ++i)
    for (auto* v : {&p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz}) (*v)[i] = rng.uniform(-1, 1) / 3;
  const std::string path = temp_path("round.data");
  write_data_file(path, p, scene, 3, "round trip");
  const DataFile d = read_data_file(path);
  EXPECT_EQ(d.title, "round trip");
  EXPECT_EQ(d.atom_types, 3);
  EXPECT_TRUE(d.has_velocities);
  EXPECT_EQ(d.box[0][0], -scene.drum.radius);
  EXPECT_EQ(d.box[2][1], scene.drum.length);
  Engine b(engine_config(scene));
  load_data_grains(b, d, path, scene);
  std::filesystem::remove(path);
  const Particles& q = b.particles();
  ASSERT_EQ(q.size(), p.size());
  for (std::size_t j = 0; j < q.size(); ++j) {
    std::size_t i = 0;
    while (p.id[i] != q.id[j]) ++i;
    EXPECT_EQ(q.species[j], p.species[i]);
    EXPECT_EQ(q.radius[j], p.radius[i]);
    EXPECT_EQ(q.inv_mass[j], p.inv_mass[i]);
    for (auto m : {&Particles::x, &Particles::y, &Particles::z, &Particles::vx, &Particles::vy, &Particles::vz,
                   &Particles::wx, &Particles::wy, &Particles::wz})
      EXPECT_EQ((q.*m)[j], (p.*m)[i]) << "grain " << q.id[j];
  }
}

TEST(DataFile, PeriodicDrumWritesItsGrainsInsideTheBox) {
  // Between list builds a periodic drum's grains pass its ends (z < 0, z >= l): the file holds them
  // wrapped into [0, l), where reading it back accepts them, the same points of the drum.
  Scene scene = parse_scene(kScene, {}, "s.toml");
  scene.drum.axis = Axis::periodic;
  Engine a(engine_config(scene));
  insert_grains(a, scene);
  Particles& p = a.particles();
  const double l = scene.drum.length;
  p.z[0] = l + 1e-4;
  p.z[1] = -1e-4;
  const std::string path = temp_path("periodic.data");
  write_data_file(path, p, scene, 2, "periodic");
  // A broken state stays broken in the file: not wrapped onto a finite z.
  const std::string broken = temp_path("broken.data");
  Particles nan_z = p;
  nan_z.z[2] = std::nan("");
  write_data_file(broken, nan_z, scene, 2, "broken");
  try {
    read_data_file(broken);
    ADD_FAILURE() << "a grain with a NaN z was read back";
  } catch (const DataFileError& e) {
    EXPECT_NE(std::string(e.what()).find("z: not a finite number"), std::string::npos) << e.what();
  }
  std::filesystem::remove(broken);
  Engine b(engine_config(scene));
  load_data_grains(b, read_data_file(path), path, scene);
  std::filesystem::remove(path);
  const Particles& q = b.particles();
  ASSERT_EQ(q.size(), p.size());
  for (std::size_t j = 0; j < q.size(); ++j) {
    std::size_t i = 0;
    while (p.id[i] != q.id[j]) ++i;
    EXPECT_GE(q.z[j], 0.0);
    EXPECT_LT(q.z[j], l);
    // The wrap subtracts l once at most: exact to the rounding of that subtraction.
    EXPECT_NEAR(std::remainder(q.z[j] - p.z[i], l), 0.0, 1e-15) << "grain " << q.id[j];
  }
}

TEST(DataFile, ReadsWhatLammpsWrites) {
  // write_data's form: section comments, image flags, a Masses-free sphere file with Pair Coeffs.
  const std::string path = temp_path("lammps.data");
  write_text(path,
             "LAMMPS data file via write_data, version 29 Sep 2021, timestep = 500\n\n2 atoms\n2 atom types\n"
             "0 bonds\n\n-0.1 0.1 xlo xhi\n-0.1 0.1 ylo yhi\n-0.002 0.052 zlo zhi\n\n"
             "Pair Coeffs # granular\n\n1 hooke 120 0.00108\n2 hooke 240 0.00432\n\n"
             "Atoms # sphere\n\n2 2 9.6e-03 6.0000000000000000e+02 1.0e-3 -2.0e-2 2.5e-2 0 0 0\n"
             "1 1 4.8e-03 600 -1.0e-3 -2.2e-2 1.0e-2 0 0 0\n\n"
             "Velocities\n\n1 0.1 0.2 0.3 1 2 3\n2 -0.1 -0.2 -0.3 -1 -2 -3\n");
  const Scene scene = parse_scene(kScene, {}, "s.toml");
  Engine e(engine_config(scene));
  load_data_grains(e, read_data_file(path), path, scene);
  std::filesystem::remove(path);
  const Particles& p = e.particles();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.id[0], 1);  // file id 2: drumseg ids are file ids - 1
  EXPECT_EQ(p.species[0], large);
  EXPECT_EQ(p.species[1], small);
  EXPECT_EQ(p.radius[1], scene.grains.small_radius);  // the scene's value, not the file's digits
  EXPECT_EQ(p.vx[1], 0.1);
  EXPECT_EQ(p.wz[0], -3.0);
}

TEST(DataFile, ErrorsNameTheLine) {
  const std::string a1 = "1 1 0.0048 600 0 -0.02 0.02\n", a2 = "2 2 0.0096 600 0.01 -0.015 0.03\n";
  EXPECT_EQ(error_of(kHeader + a1 + a2), "");
  EXPECT_EQ(error_of(kHeader + a1 + "2 2 0.0097 600 0.01 -0.015 0.03\n"),
            ":13: diameter 0.0097 of type 2 is not 2 x grains.large_radius = 0.0096");
  EXPECT_EQ(error_of(kHeader + a1 + "2 2 0.0096 700 0.01 -0.015 0.03\n"),
            ":13: density 700 is not grains.density = 600");
  EXPECT_NE(error_of(kHeader + a1 + "2 2 0.0096 600 0.01 -0.029 0.03\n").find(":13: grain 2 at (0.01, -0.029, 0.03) is outside the drum"),
            std::string::npos);
  EXPECT_NE(error_of(kHeader + a1 + "2 2 0.0096 600 0.01 -0.015 0.0505\n").find(":13: grain 2"), std::string::npos);
  EXPECT_EQ(error_of(kHeader + a1 + "2 3 0.0096 600 0.01 -0.015 0.03\n"), ":13: atom type 3 outside 1..2");
  EXPECT_EQ(error_of(kHeader + a1 + "2 2 0.0096 600 0.01 -0.015\n"),
            ":13: Atoms: expected id type diameter density x y z [ix iy iz] (atom_style sphere), got 6 columns");
  EXPECT_EQ(error_of(kHeader + a1 + "2 2 0.0096 600 0.01 -0.0x15 0.03\n"), ":13: y: not a finite number (got \"-0.0x15\")");
  EXPECT_EQ(error_of(kHeader + a1 + "1 2 0.0096 600 0.01 -0.015 0.03\n"), ":13: atom id 1 appears twice");
  EXPECT_EQ(error_of(kHeader + a1), ":10: Atoms: 1 entries, the header says 2 atoms");
  EXPECT_EQ(error_of(kHeader + a1 + a2 + "\nVelocities\n\n1 0 0 0 0 0 0\n"), ":15: Velocities: 1 entries for 2 atoms");
  EXPECT_EQ(error_of(kHeader + a1 + a2 + "\nBonds\n\n1 1 1 2\n"), ":15: unsupported section \"Bonds\"");
  EXPECT_EQ(error_of("t\n\n2 atoms\n5 bonds\n"), ":4: unsupported header line \"5 bonds\"");
  EXPECT_EQ(error_of("t\n\n2 atoms\n"), ": no xlo xhi header line");
}

TEST(DataFile, MissingFile) {
  EXPECT_THROW(read_data_file(temp_path("absent.data")), DataFileError);
}

}  // namespace
}  // namespace drumseg::dem
