#include "fields/band_history.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace drumseg::fields {

const char* name(EventType e) {
  switch (e) {
    case EventType::birth: return "birth";
    case EventType::death: return "death";
    case EventType::merging: return "merging";
    case EventType::splitting: return "splitting";
  }
  return "?";
}

namespace {

bool overlap(const Band& a, const Band& b) { return a.kind == b.kind && a.lower < b.upper && b.lower < a.upper; }

std::vector<std::vector<std::size_t>> overlaps(const std::vector<Band>& from, const std::vector<Band>& to) {
  std::vector<std::vector<std::size_t>> out(from.size());
  for (std::size_t a = 0; a < from.size(); ++a)
    for (std::size_t b = 0; b < to.size(); ++b)
      if (overlap(from[a], to[b])) out[a].push_back(b);
  return out;
}

}  // namespace

BandHistory follow_bands(const std::vector<std::vector<Band>>& frames, const std::vector<double>& rotations) {
  if (frames.size() != rotations.size()) throw std::invalid_argument("follow_bands: frames and times differ in count");
  BandHistory h;
  const auto start_track = [&](const Band& b, std::size_t frame) {
    const int id = static_cast<int>(h.tracks.size());
    h.tracks.push_back({id, b.kind, frame, {b.position()}, {b.width()}});
    return id;
  };
  const auto extend = [&](int id, const Band& b) {
    h.tracks[static_cast<std::size_t>(id)].position.push_back(b.position());
    h.tracks[static_cast<std::size_t>(id)].width.push_back(b.width());
  };
  if (frames.empty()) return h;
  h.track_of.emplace_back();
  for (const Band& b : frames[0]) h.track_of[0].push_back(start_track(b, 0));

  for (std::size_t f = 1; f < frames.size(); ++f) {
    const auto& prev = frames[f - 1];
    const auto& cur = frames[f];
    const auto forward = overlaps(prev, cur);
    const auto backward = overlaps(cur, prev);
    std::vector<int> ids(cur.size(), -1);
    const auto ids_of = [&](const std::vector<std::size_t>& bands, const std::vector<int>& of) {
      std::vector<int> out;
      for (std::size_t b : bands) out.push_back(of[b]);
      return out;
    };
    // Old bands that die or split.
    for (std::size_t a = 0; a < prev.size(); ++a) {
      if (forward[a].empty())
        h.events.push_back({EventType::death, prev[a].kind, f, rotations[f], prev[a].position(), {h.track_of[f - 1][a]}, {}});
    }
    for (std::size_t b = 0; b < cur.size(); ++b) {
      const auto& parents = backward[b];
      if (parents.size() == 1 && forward[parents[0]].size() == 1) {
        ids[b] = h.track_of[f - 1][parents[0]];
        extend(ids[b], cur[b]);
      } else {
        ids[b] = start_track(cur[b], f);
      }
    }
    for (std::size_t b = 0; b < cur.size(); ++b) {
      const auto& parents = backward[b];
      if (parents.empty())
        h.events.push_back({EventType::birth, cur[b].kind, f, rotations[f], cur[b].position(), {}, {ids[b]}});
      else if (parents.size() > 1)
        h.events.push_back({EventType::merging, cur[b].kind, f, rotations[f], cur[b].position(),
                            ids_of(parents, h.track_of[f - 1]), {ids[b]}});
    }
    for (std::size_t a = 0; a < prev.size(); ++a)
      if (forward[a].size() > 1)
        h.events.push_back({EventType::splitting, prev[a].kind, f, rotations[f], prev[a].position(),
                            {h.track_of[f - 1][a]}, ids_of(forward[a], ids)});
    h.track_of.push_back(std::move(ids));
  }
  return h;
}

namespace {

// The same bands: as many, of the same kinds in order, each overlapping its counterpart.
bool same_bands(const std::vector<Band>& a, const std::vector<Band>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (!overlap(a[k], b[k])) return false;
  return true;
}

}  // namespace

std::vector<std::vector<Band>> lasting_band_frames(const SpaceTimeField& c, const SpaceTimeField& sd,
                                                   const BandOptions& options) {
  c.check("lasting_band_frames");
  if (sd.values.size() != c.values.size()) throw std::invalid_argument("lasting_band_frames: sd and counts differ in size");
  const SpaceTimeField profile = smoothed(c, options);
  BandOptions in_time = options;
  in_time.smooth_slices = 1;
  const SpaceTimeField sums = smoothed(c, in_time);
  const std::size_t nt = c.n_t(), nz = c.n_z();
  std::vector<signed char> previous(nz, 0);
  std::vector<std::vector<Band>> frames;
  for (std::size_t t = 0; t < nt; ++t) {
    const RunNoise noise{sums.row(t), sd.row(t), options.min_significance, options.keep_significance,
                         t > 0 ? std::span<const signed char>(previous) : std::span<const signed char>()};
    frames.push_back(detect_bands(profile.row(t), profile.z, profile.length, options.min_width_slices, &noise));
    std::fill(previous.begin(), previous.end(), 0);
    for (const Band& b : frames.back())
      for (std::size_t j = b.first_slice; j <= b.last_slice; ++j) previous[j] = b.kind == BandKind::small ? 1 : 2;
  }
  // A change that is undone within min_life_rotations was noise: those frames keep the bands before it.
  const double frame_dt = nt > 1 ? (c.rotations.back() - c.rotations.front()) / static_cast<double>(nt - 1) : 1.0;
  const auto life = static_cast<std::size_t>(std::max(1.0, std::round(options.min_life_rotations / frame_dt)));
  for (std::size_t t = 1; t < nt; ++t) {
    if (same_bands(frames[t], frames[t - 1])) continue;
    for (std::size_t g = t + 1; g < nt && g <= t + life; ++g)
      if (same_bands(frames[g], frames[t - 1])) {
        for (std::size_t k = t; k < g; ++k) frames[k] = frames[t - 1];
        t = g;
        break;
      }
  }
  return frames;
}

}  // namespace drumseg::fields
