// Where a band's large grains go (paper, fig. 5a). At an origin snapshot every large grain gets
// the index of the L-band it sits in (a grain in an S-band or on an edge: the nearest L-band);
// at each later snapshot the grains are assigned to that snapshot's L-bands the same way, which
// gives the composition of every later L-band by origin and, for every origin band, the share of
// its grains in each later band. Grains are matched across snapshots by id.
#pragma once

#include "fields/bands.hpp"
#include "fields/h5.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace drumseg::fields {

struct Snapshot {
  std::string name;  // group under /snapshots
  double rotations = 0;
  std::vector<double> x, y, z, radius;  // x and y empty when the file kept only z (drumseg compact)
  std::vector<std::uint8_t> species;  // 0 small, 1 large
  std::vector<std::int64_t> id;
};

std::vector<Snapshot> read_snapshots(const h5::File& run);  // empty when the file has none

// Index among the L-bands of `bands` (0 = leftmost L-band) of the one nearest z; -1 if none.
int large_band_at(double z, const std::vector<Band>& bands);

struct Composition {
  double rotations = 0;
  std::vector<Band> large_bands;                 // the L-bands of this snapshot
  std::vector<std::vector<double>> by_origin;    // [band][origin]: share of the band's grains
  std::vector<std::vector<double>> destination;  // [origin][band]: share of the origin's grains
};

struct Tracking {
  double origin_rotations = 0;
  std::vector<Band> origin_bands;  // the L-bands at the origin snapshot
  std::vector<int> origin_of;      // per grain of the origin snapshot; -1 for small grains
  std::vector<Composition> later;  // one per snapshot after the origin
};

// bands_per_snapshot[s]: the bands of the field frame nearest snapshot s.
Tracking track_grains(const std::vector<Snapshot>& snaps, std::size_t origin,
                      const std::vector<std::vector<Band>>& bands_per_snapshot);

}  // namespace drumseg::fields
