#include "fields/band_history.hpp"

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

}  // namespace drumseg::fields
