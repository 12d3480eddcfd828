// An XDMF 3 sidecar for a run file, so that ParaView opens it with the reader it picks (Xdmf3ReaderS):
// the particle snapshots as a temporal collection of point clouds (radius, species, label, id,
// velocity where stored), and the slice fields as a 2-D rectilinear grid (z in m by rotations) with
// one attribute per field. Positions, velocities and the point cells are written interleaved to
// XDMF_PATH.h5 beside it (the one layout that reader takes); the rest is read from the run file.
#pragma once

#include "fields/h5.hpp"

#include <string>

namespace drumseg::fields {

// Writes xdmf_path and xdmf_path.h5; the HDF5 references name run_reference (the run file's path as the sidecar
// should see it, e.g. relative to the sidecar's folder).
void write_xdmf(const h5::File& run, const std::string& run_reference, const std::string& xdmf_path);

}  // namespace drumseg::fields
