#include "fields/oscillation.hpp"

#include "fields/band_history.hpp"
#include "fields/segregation_series.hpp"
#include "fields/windowing.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace drumseg::fields {

namespace {


std::size_t nearest_bin(double frequency, std::size_t n, double step) {
  return static_cast<std::size_t>(std::lround(std::abs(frequency) * static_cast<double>(n) * step));
}

KindOscillation kind_oscillation(const BandHistory& h, BandKind kind, std::size_t frames, double step,
                                 double frequency, const OscillationOptions& options) {
  KindOscillation k;
  for (const BandTrack& t : h.tracks) {
    if (t.kind != kind || static_cast<double>(t.position.size()) < options.min_track_share * static_cast<double>(frames) ||
        t.position.size() < 4)
      continue;
    const std::size_t bin = nearest_bin(frequency, t.position.size(), step);
    if (bin >= t.position.size() / 2 + 1) continue;
    k.position_amplitude += spectrum_1d(t.position, step).amplitude(bin);
    k.width_amplitude += spectrum_1d(t.width, step).amplitude(bin);
    ++k.tracks;
  }
  if (k.tracks > 0) {
    k.position_amplitude /= k.tracks;
    k.width_amplitude /= k.tracks;
  }
  return k;
}

}  // namespace

Oscillation analyse_oscillation(const SpaceTimeField& c, const OscillationOptions& options,
                                const std::function<void(int, int)>& progress) {
  const SpaceTimeField w = frames_between(c, options.from, options.to);
  if (w.n_t() < min_oscillation_frames)
    throw std::invalid_argument("spectrum: " + std::to_string(w.n_t()) + " frames in the window, need at least " +
                                std::to_string(min_oscillation_frames));
  Oscillation o;
  o.from_rotations = w.rotations.front();
  o.to_rotations = w.rotations.back();
  o.step_rotations = uniform_step(w.rotations, "spectrum");
  o.alpha = options.alpha;
  o.spectrum = power_spectrum_2d(w);
  o.line = strongest_line(o.spectrum, options.significance.line);
  o.significance = line_significance(o.spectrum, o.line, options.significance, progress);
  o.oscillating = o.significance.p_value <= options.alpha;
  o.period_rotations = o.line.frequency != 0 ? 1 / std::abs(o.line.frequency) : 0;

  const SegregationSeries seg = segregation_series(w);
  o.left = spectrum_1d(seg.left, o.step_rotations);
  o.right = spectrum_1d(seg.right, o.step_rotations);
  o.band_from = options.band_from;
  o.band_to = options.band_to;
  o.band_rms_left = band_rms(o.left, o.band_from, o.band_to);
  o.band_rms_right = band_rms(o.right, o.band_from, o.band_to);
  // The 1-D bins of a series of n_t frames are the 2-D rows' |m|; without a line, take the
  // partials' own strongest bin of their summed power.
  if (o.oscillating) {
    o.partial_bin = std::min(o.line.row, w.n_t() - o.line.row);
  } else {
    Spectrum1D sum = o.left;
    for (std::size_t m = 0; m < sum.power.size(); ++m) sum.power[m] += o.right.power[m];
    o.partial_bin = dominant_bin(sum, options.significance.line.min_frequency_bin);
  }
  o.period_partials_rotations = o.partial_bin > 0 ? 1 / o.left.frequency[o.partial_bin] : 0;
  o.phase_left_right_rad = cross_phase(o.left, o.right, o.partial_bin);

  const BandHistory h = follow_bands(detect_band_frames(w, options.bands), w.rotations);
  const double f = o.left.frequency[o.partial_bin];
  o.small = kind_oscillation(h, BandKind::small, w.n_t(), o.step_rotations, f, options);
  o.large = kind_oscillation(h, BandKind::large, w.n_t(), o.step_rotations, f, options);
  for (KindOscillation* k : {&o.small, &o.large})
    if (o.oscillating && k->tracks > 0) k->oscillates = k->position_amplitude >= k->width_amplitude ? "position" : "width";
  return o;
}

void write_spectra(h5::File& run, const Oscillation& o) {
  run.remove("/spectra");
  run.write("/spectra/power", o.spectrum.power, {o.spectrum.n_t, o.spectrum.n_k});
  run.set_attr("/spectra/power", "layout", std::string("rows: frequency in FFT order; columns: wavenumber >= 0"));
  run.write("/spectra/frequency", o.spectrum.frequency);
  run.set_attr("/spectra/frequency", "unit", std::string("1/rotation"));
  run.write("/spectra/wavenumber", o.spectrum.wavenumber);
  run.set_attr("/spectra/wavenumber", "unit", std::string("1/m"));
  run.write("/spectra/partials/frequency", o.left.frequency);
  run.write("/spectra/partials/left_power", o.left.power);
  run.write("/spectra/partials/right_power", o.right.power);
  const std::pair<const char*, double> numbers[] = {
      {"from_rotations", o.from_rotations},
      {"to_rotations", o.to_rotations},
      {"peak_frequency_per_rotation", o.line.frequency},
      {"peak_wavenumber_per_m", o.line.wavenumber},
      {"peak_ratio", o.line.ratio},
      {"peak_p_value", o.significance.p_value},
      {"peak_significance", o.significance.significance()},
      {"alpha", o.alpha},
      {"period_rotations", o.period_rotations},
      {"period_partials_rotations", o.period_partials_rotations},
      {"phase_left_right_rad", o.phase_left_right_rad},
      {"small_position_amplitude_m", o.small.position_amplitude},
      {"small_width_amplitude_m", o.small.width_amplitude},
      {"large_position_amplitude_m", o.large.position_amplitude},
      {"large_width_amplitude_m", o.large.width_amplitude},
  };
  for (const auto& [key, value] : numbers) run.set_attr("/spectra", key, value);
  run.set_attr("/spectra", "oscillating", static_cast<std::int64_t>(o.oscillating));
  run.set_attr("/spectra", "surrogates", static_cast<std::int64_t>(o.significance.surrogates));
  run.set_attr("/spectra", "small_band_oscillates", o.small.oscillates);
  run.set_attr("/spectra", "large_band_oscillates", o.large.oscillates);
  run.set_attr("/spectra", "band_from_per_rotation", o.band_from);
  run.set_attr("/spectra", "band_to_per_rotation", o.band_to);
  run.set_attr("/spectra", "band_rms_left", o.band_rms_left);
  run.set_attr("/spectra", "band_rms_right", o.band_rms_right);
  run.flush();
}

std::string oscillation_json(const Oscillation& o) {
  char buf[2048];
  std::snprintf(buf, sizeof buf,
                "{\"oscillating\": %s, \"period_rotations\": %.10g, \"peak_significance\": %.10g, "
                "\"peak_p_value\": %.10g, \"alpha\": %.10g, \"surrogates\": %d, \"phase_left_right_rad\": %.10g, "
                "\"peak_frequency_per_rotation\": %.10g, \"peak_wavenumber_per_m\": %.10g, \"peak_ratio\": %.10g, "
                "\"period_partials_rotations\": %.10g, \"from_rotations\": %.10g, \"to_rotations\": %.10g, "
                "\"band_per_rotation\": [%.10g, %.10g], \"band_rms_left\": %.10g, \"band_rms_right\": %.10g, "
                "\"small_band\": {\"tracks\": %d, \"position_amplitude_m\": %.10g, \"width_amplitude_m\": %.10g, "
                "\"oscillates\": \"%s\"}, "
                "\"large_band\": {\"tracks\": %d, \"position_amplitude_m\": %.10g, \"width_amplitude_m\": %.10g, "
                "\"oscillates\": \"%s\"}}",
                o.oscillating ? "true" : "false", o.period_rotations, o.significance.significance(),
                o.significance.p_value, o.alpha, o.significance.surrogates, o.phase_left_right_rad, o.line.frequency,
                o.line.wavenumber, o.line.ratio, o.period_partials_rotations, o.from_rotations, o.to_rotations,
                o.band_from, o.band_to, o.band_rms_left, o.band_rms_right, o.small.tracks, o.small.position_amplitude, o.small.width_amplitude, o.small.oscillates.c_str(),
                o.large.tracks, o.large.position_amplitude, o.large.width_amplitude, o.large.oscillates.c_str());
  return buf;
}

}  // namespace drumseg::fields
