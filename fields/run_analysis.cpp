#include "fields/run_analysis.hpp"

#include <algorithm>
#include <cmath>

namespace drumseg::fields {

namespace {

std::size_t nearest_frame(const std::vector<double>& rotations, double r) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < rotations.size(); ++i)
    if (std::abs(rotations[i] - r) < std::abs(rotations[best] - r)) best = i;
  return best;
}

std::size_t large_count(const std::vector<Band>& bands) {
  return static_cast<std::size_t>(
      std::count_if(bands.begin(), bands.end(), [](const Band& b) { return b.kind == BandKind::large; }));
}

// Sets o's window to the frames from the first with a band to the last before the first merging;
// returns the rule taken. Too short a window (the spectrum's least) leaves the whole run.
std::string before_merging(const std::vector<std::vector<Band>>& bands, const BandHistory& h,
                           const std::vector<double>& rotations, OscillationOptions& o) {
  std::size_t first = 0;
  while (first < bands.size() && bands[first].empty()) ++first;
  o.from = -std::numeric_limits<double>::infinity();
  o.to = std::numeric_limits<double>::infinity();
  if (first == bands.size()) return "the whole run: no band stands out";
  std::size_t end = bands.size();
  for (const BandEvent& e : h.events)
    if (e.type == EventType::merging && e.frame > first) {
      end = e.frame;
      break;
    }
  if (end - first < min_oscillation_frames)
    return "the whole run: " + std::to_string(end - first) + " frames between the first band and the first merging";
  o.from = rotations[first];
  o.to = rotations[end - 1];
  return end == bands.size() ? "from the first band to the end (no merging)" : "from the first band to the first merging";
}

}  // namespace

RunAnalysis analyse_run(const h5::File& run, const RunAnalysisOptions& options,
                        const std::function<void(int, int)>& progress) {
  RunAnalysis a;
  a.fields = read_run_fields(run);
  const SpaceTimeField& c = a.fields.small;
  a.segregation = segregation_series(c);
  if (a.fields.noise) a.floor = segregation_floor(*a.fields.noise);
  a.bands = band_frames(a.fields, options.oscillation.bands);
  a.history = follow_bands(a.bands, c.rotations);
  a.coarsening = coarsening(a.bands, c.rotations, a.segregation.total, options.coarsening);
  if (a.fields.core) {
    const double threshold = std::isnan(options.core_threshold) ? a.fields.mixed_small_fraction : options.core_threshold;
    a.core = radial_core(a.bands, a.history, *a.fields.core, threshold);
  }
  OscillationOptions oscillation = options.oscillation;
  if (options.before_merging) {
    a.window_rule = before_merging(a.bands, a.history, c.rotations, oscillation);
  }
  a.oscillation = analyse_oscillation(c, oscillation, progress);
  a.snapshots = read_snapshots(run);
  if (a.snapshots.empty()) return a;
  std::vector<std::vector<Band>> snapshot_bands;
  for (const Snapshot& s : a.snapshots) {
    a.snapshot_frame.push_back(nearest_frame(c.rotations, s.rotations));
    snapshot_bands.push_back(a.bands[a.snapshot_frame.back()]);
  }
  // The scene's label time is the origin it asks for (run C's 40 rotations, the paper's fig. 5a).
  double origin_rotations = options.origin_rotations;
  if (std::isnan(origin_rotations) && run.has_attr("/scene", "output.label_time") &&
      run.attr_double("/scene", "output.label_time") > 0)
    origin_rotations = run.attr_double("/scene", "output.label_time");
  if (std::isnan(origin_rotations)) {
    // Bands exist once Delta_seg has grown to half its final value; before that the "bands" of a
    // frame are the noise of a mixed bed.
    const double half = 0.5 * a.segregation.total.back();
    std::size_t formed = 0;
    while (formed + 1 < c.n_t() && a.segregation.total[formed] < half) ++formed;
    bool found = false;
    for (std::size_t s = 0; s < a.snapshots.size(); ++s) {
      if (a.snapshots[s].rotations < c.rotations[formed]) continue;
      if (!found || large_count(snapshot_bands[s]) > large_count(snapshot_bands[a.origin_snapshot])) a.origin_snapshot = s;
      found = true;
    }
  } else {
    std::vector<double> times;
    for (const Snapshot& s : a.snapshots) times.push_back(s.rotations);
    a.origin_snapshot = nearest_frame(times, origin_rotations);
  }
  if (large_count(snapshot_bands[a.origin_snapshot]) > 0)
    a.tracking = track_grains(a.snapshots, a.origin_snapshot, snapshot_bands);
  if (snapshot_bands[a.origin_snapshot].size() > large_count(snapshot_bands[a.origin_snapshot]))
    a.small_tracking = track_grains(a.snapshots, a.origin_snapshot, snapshot_bands, BandKind::small);
  return a;
}

}  // namespace drumseg::fields
