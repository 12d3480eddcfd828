// Bands followed from frame to frame, and the events that change them. Two bands of one kind in
// consecutive frames are the same band when they overlap and neither overlaps another band of
// that kind; otherwise the change is an event:
//   birth     a band that overlaps no band of its kind in the previous frame,
//   death     a band that overlaps none in the next frame,
//   merging   a band that overlaps two or more bands of its kind in the previous frame,
//   splitting a band that overlaps two or more in the next frame.
// A merged or split band starts a new track; the bands it came from end there. The bands of the
// first frame are where tracks start, not births.
#pragma once

#include "fields/bands.hpp"

#include <string>
#include <vector>

namespace drumseg::fields {

struct BandTrack {
  int id = 0;
  BandKind kind = BandKind::small;
  std::size_t first_frame = 0;          // frame of position[0]
  std::vector<double> position, width;  // one entry per frame of the track's life (m)
  std::size_t last_frame() const { return first_frame + position.size() - 1; }
};

enum class EventType { birth, death, merging, splitting };
const char* name(EventType e);

struct BandEvent {
  EventType type = EventType::birth;
  BandKind kind = BandKind::small;
  std::size_t frame = 0;  // first frame after the change
  double rotations = 0;
  double position = 0;    // m: the new band's (birth, merging), the old band's (death, splitting)
  std::vector<int> from, to;  // track ids before and after
};

struct BandHistory {
  std::vector<BandTrack> tracks;
  std::vector<BandEvent> events;
  std::vector<std::vector<int>> track_of;  // [frame][band index] -> track id
};

BandHistory follow_bands(const std::vector<std::vector<Band>>& frames, const std::vector<double>& rotations);

// Bands of every frame of counts c that stand out from counting noise (sd: a random mixture's
// standard deviation of each slice's count, fields/noise_floor.hpp; BandOptions' min_significance
// for a new band, keep_significance for one over a band of its kind of the frame before) and last:
// a change of the frame's bands undone within BandOptions::min_life_rotations (a band that vanishes
// and returns, two that join and part again, one that appears and goes) was noise, and the frames
// in between keep the bands before it.
std::vector<std::vector<Band>> lasting_band_frames(const SpaceTimeField& c, const SpaceTimeField& sd,
                                                   const BandOptions& options);

}  // namespace drumseg::fields
