// An XDMF 3 sidecar for a run file, so that ParaView (Xdmf3 reader) opens it: the particle
// snapshots as a temporal collection of point clouds (radius, species, label, id, velocity), and
// the slice fields as a 2-D rectilinear grid (z in m by rotations) with one attribute per field.
#pragma once

#include "fields/h5.hpp"

#include <string>

namespace drumseg::fields {

// Writes xdmf_path; the HDF5 references name run_reference (the run file's path as the sidecar
// should see it, e.g. relative to the sidecar's folder).
void write_xdmf(const h5::File& run, const std::string& run_reference, const std::string& xdmf_path);

}  // namespace drumseg::fields
