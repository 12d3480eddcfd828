#include "fields/grain_tracking.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

namespace drumseg::fields {

std::vector<Snapshot> read_snapshots(const h5::File& run) {
  std::vector<Snapshot> out;
  if (!run.exists("/snapshots")) return out;
  for (const std::string& name : run.children("/snapshots")) {
    const std::string g = "/snapshots/" + name;
    Snapshot s;
    s.name = name;
    s.rotations = run.attr_double(g, "rotations");
    s.z = run.read<double>(g + "/z");
    s.species = run.read<std::uint8_t>(g + "/species");
    s.id = run.read<std::int64_t>(g + "/id");
    // A compact copy (drumseg compact) may keep z alone and no radii: the radii are the species'.
    if (run.exists(g + "/x")) s.x = run.read<double>(g + "/x");
    if (run.exists(g + "/y")) s.y = run.read<double>(g + "/y");
    if (run.exists(g + "/radius")) {
      s.radius = run.read<double>(g + "/radius");
    } else {
      const double r[2] = {run.attr_double("/scene", "grains.small_radius"), run.attr_double("/scene", "grains.large_radius")};
      for (const std::uint8_t sp : s.species) s.radius.push_back(r[sp == 0 ? 0 : 1]);
    }
    const std::size_t n = s.z.size();
    const auto fits = [n](const std::vector<double>& v) { return v.empty() || v.size() == n; };
    if (!fits(s.x) || !fits(s.y) || s.radius.size() != n || s.species.size() != n || s.id.size() != n)
      throw std::runtime_error(run.path() + ": arrays of " + g + " differ in length");
    out.push_back(std::move(s));
  }
  return out;
}

int band_at(double z, const std::vector<Band>& bands, BandKind kind) {
  int best = -1, index = 0;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const Band& b : bands) {
    if (b.kind != kind) continue;
    const double d = z < b.lower ? b.lower - z : (z > b.upper ? z - b.upper : 0.0);
    if (d < best_distance) {
      best_distance = d;
      best = index;
    }
    ++index;
  }
  return best;
}

namespace {

std::vector<Band> of_kind(const std::vector<Band>& bands, BandKind kind) {
  std::vector<Band> out;
  for (const Band& b : bands)
    if (b.kind == kind) out.push_back(b);
  return out;
}

std::vector<std::vector<double>> normalised_rows(std::vector<std::vector<double>> m) {
  for (auto& row : m) {
    double sum = 0;
    for (double v : row) sum += v;
    if (sum > 0)
      for (double& v : row) v /= sum;
  }
  return m;
}

}  // namespace

Tracking track_grains(const std::vector<Snapshot>& snaps, std::size_t origin,
                      const std::vector<std::vector<Band>>& bands_per_snapshot, BandKind kind) {
  if (origin >= snaps.size() || bands_per_snapshot.size() != snaps.size())
    throw std::invalid_argument("track_grains: origin or band list does not match the snapshots");
  const std::uint8_t species = kind == BandKind::large ? 1 : 0;
  Tracking t;
  t.kind = kind;
  const Snapshot& o = snaps[origin];
  t.origin_rotations = o.rotations;
  t.origin_bands = of_kind(bands_per_snapshot[origin], kind);
  const std::size_t n_origin = t.origin_bands.size();
  std::unordered_map<std::int64_t, int> origin_by_id;
  for (std::size_t i = 0; i < o.z.size(); ++i) {
    const int band = o.species[i] == species ? band_at(o.z[i], bands_per_snapshot[origin], kind) : -1;
    t.origin_of.push_back(band);
    if (band >= 0) origin_by_id.emplace(o.id[i], band);
  }
  for (std::size_t s = origin + 1; s < snaps.size(); ++s) {
    Composition c;
    c.rotations = snaps[s].rotations;
    c.bands = of_kind(bands_per_snapshot[s], kind);
    std::vector<std::vector<double>> counts(c.bands.size(), std::vector<double>(n_origin, 0.0));
    for (std::size_t i = 0; i < snaps[s].z.size(); ++i) {
      const auto found = origin_by_id.find(snaps[s].id[i]);
      if (found == origin_by_id.end()) continue;
      const int band = band_at(snaps[s].z[i], bands_per_snapshot[s], kind);
      if (band >= 0) counts[static_cast<std::size_t>(band)][static_cast<std::size_t>(found->second)] += 1;
    }
    std::vector<std::vector<double>> transposed(n_origin, std::vector<double>(c.bands.size(), 0.0));
    for (std::size_t b = 0; b < counts.size(); ++b)
      for (std::size_t k = 0; k < n_origin; ++k) transposed[k][b] = counts[b][k];
    c.by_origin = normalised_rows(std::move(counts));
    c.destination = normalised_rows(std::move(transposed));
    t.later.push_back(std::move(c));
  }
  return t;
}

}  // namespace drumseg::fields
