// LAMMPS / LIGGGHTS data files (atom_style sphere or granular): the state of the grains in the
// form both codes read with `read_data`, so that drumseg and its peers start from one packing.
//
//   Atoms:      id type diameter density x y z [ix iy iz]
//   Velocities: id vx vy vz wx wy wz
//
// Type 1 is the small species, type 2 the large one; further declared types hold no atoms (a
// LIGGGHTS input needs a type for its wall material). Numbers are written with 17 significant
// digits, so a state read back is bitwise the state written.
#pragma once

#include "dem/engine.hpp"
#include "dem/scene.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace drumseg::dem {

// One line, "FILE:LINE: reason" (or "FILE: reason" when no line is to blame).
class DataFileError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

struct DataGrain {
  std::int64_t id = 0;  // as in the file (LAMMPS ids start at 1)
  int type = 0;
  double diameter = 0, density = 0;
  double x = 0, y = 0, z = 0;
  double vx = 0, vy = 0, vz = 0, wx = 0, wy = 0, wz = 0;
  int line = 0;  // of its Atoms entry, for messages
};

struct DataFile {
  std::string title;      // the first line
  int atom_types = 2;
  double box[3][2] = {};  // lo, hi along x, y, z
  std::vector<DataGrain> grains;  // in the order of the Atoms section
  bool has_velocities = false;
};

// Writes the grains sorted by id, with file ids = drumseg ids + 1; the box is the drum's
// bounding box. `atom_types` >= 2 is what the header declares.
void write_data_file(const std::string& path, const Particles& p, const Scene& scene, int atom_types,
                     const std::string& title);

// Parses the file (also what LAMMPS and LIGGGHTS `write_data` produce: image flags, section
// comments, extra sections such as Pair Coeffs are skipped). Throws DataFileError.
DataFile read_data_file(const std::string& path);

// Puts the file's grains into an empty engine, at the file's velocities; ids become file id - 1.
// Each grain's type must be 1 or 2 and its diameter and density those of the scene's species
// within a relative 1e-6 (a file another code wrote with fewer digits passes; the scene's values
// are used). Each must lie inside the drum: centre within the cylinder and between the caps (a
// periodic axis: within [0, l)), overlapping the walls by at most time.max_overlap of its radius.
// Throws DataFileError naming the file and the grain's line.
void load_data_grains(Engine& engine, const DataFile& file, const std::string& path, const Scene& scene);

}  // namespace drumseg::dem
