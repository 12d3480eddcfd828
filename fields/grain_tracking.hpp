// Where a band's grains go (paper, fig. 5a), for either kind: at an origin snapshot every grain of
// the kind tracked (large grains and L-bands, or small grains and S-bands) gets the index of the
// band of that kind it sits in (a grain elsewhere: the nearest such band); at each later snapshot
// the grains are assigned to that snapshot's bands the same way, which gives the composition of
// every later band by origin and, for every origin band, the share of its grains in each later
// band: an L-band that merges whole into one neighbour, an S-band that splits and feeds both.
// Grains are matched across snapshots by id.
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

// Index among the bands of `kind` in `bands` (0 = leftmost) of the one nearest z; -1 if none.
int band_at(double z, const std::vector<Band>& bands, BandKind kind);
inline int large_band_at(double z, const std::vector<Band>& bands) { return band_at(z, bands, BandKind::large); }

struct Composition {
  double rotations = 0;
  std::vector<Band> bands;                       // this snapshot's bands of the kind tracked
  std::vector<std::vector<double>> by_origin;    // [band][origin]: share of the band's grains
  std::vector<std::vector<double>> destination;  // [origin][band]: share of the origin's grains
};

struct Tracking {
  BandKind kind = BandKind::large;  // L-bands and large grains, or S-bands and small grains
  double origin_rotations = 0;
  std::vector<Band> origin_bands;  // the bands of that kind at the origin snapshot
  std::vector<int> origin_of;      // per grain of the origin snapshot; -1 for the other species
  std::vector<Composition> later;  // one per snapshot after the origin
};

// bands_per_snapshot[s]: the bands of the field frame nearest snapshot s.
Tracking track_grains(const std::vector<Snapshot>& snaps, std::size_t origin,
                      const std::vector<std::vector<Band>>& bands_per_snapshot, BandKind kind = BandKind::large);

}  // namespace drumseg::fields
