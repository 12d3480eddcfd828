#include "apps/report_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace drumseg::apps {

namespace {

std::string num(double v, const char* format = "%.3g") {
  if (std::isnan(v)) return "none";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string tracks(int n) { return std::to_string(n) + (n == 1 ? " track" : " tracks"); }

std::string percent(double share) { return num(100 * share, "%.1f") + " %"; }

// Where each origin band's grains went by the last snapshot, and what each last band is made of.
void tracking_lines(std::ostringstream& md, const fields::Tracking& t) {
  const char k = fields::letter(t.kind);
  md << "  - origin: the " << t.origin_bands.size() << " " << k << (t.origin_bands.size() == 1 ? "-band" : "-bands")
     << " at rotation " << num(t.origin_rotations)
     << " (their " << (t.kind == fields::BandKind::large ? "large" : "small") << " grains)\n";
  if (t.later.empty()) return;
  const auto& last = t.later.back();
  for (std::size_t o = 0; o < last.destination.size(); ++o) {
    md << "  - grains of origin " << k << "-band " << o + 1 << " at rotation " << num(last.rotations) << ": ";
    for (std::size_t b = 0; b < last.destination[o].size(); ++b)
      md << percent(last.destination[o][b]) << " in " << k << "-band " << b + 1 << (b + 1 < last.destination[o].size() ? ", " : "");
    md << "\n";
  }
  for (std::size_t b = 0; b < last.by_origin.size(); ++b) {
    md << "  - " << k << "-band " << b + 1 << " at rotation " << num(last.rotations) << " is made of: ";
    for (std::size_t o = 0; o < last.by_origin[b].size(); ++o)
      md << percent(last.by_origin[b][o]) << " from origin " << o + 1 << (o + 1 < last.by_origin[b].size() ? ", " : "");
    md << "\n";
  }
}

void numbers_for(std::ostringstream& md, const std::string& file, const fields::RunAnalysis& a) {
  const auto& s = a.segregation;
  const auto& c = a.coarsening;
  const auto& o = a.oscillation;
  if (file == "segregation.png") {
    md << "  - Delta_seg: first frame " << num(s.total.front()) << ", last " << num(s.total.back())
       << "; Delta_left last " << num(s.left.back()) << ", Delta_right last " << num(s.right.back()) << "\n";
    if (a.floor)
      md << "  - a random mixture at these slice contents gives Delta_seg " << num(a.floor->total.back())
         << " (the noise floor, last frame; first " << num(a.floor->total.front()) << "): Delta_seg exceeds it by "
         << num(s.total.back() - a.floor->total.back()) << " at the end, by " << num(s.total.front() - a.floor->total.front())
         << " at the start\n";
    md << "  - plateau of Delta_seg from rotation " << num(c.plateau_start_rotations) << "\n";
  } else if (file == "band_count.png") {
    md << "  - bands in the last frame: " << c.count.back() << " (" << c.count_small.back() << " S, "
       << c.count_large.back() << " L); bands at the end walls: " << c.left_wall << " (left), " << c.right_wall
       << " (right); S-band at the left wall in " << percent(c.left_wall_small_share) << " of frames, at the right in "
       << percent(c.right_wall_small_share) << "\n"
       << "  - last change of N at rotation " << num(c.last_change_rotations) << "; arrest at rotation "
       << num(c.arrest_rotations) << (c.arrested ? " (arrested)" : " (not arrested within the run)") << "\n"
       << "  - events: ";
    int shown = 0;
    for (const auto& e : a.history.events) {
      if (shown++ == 12) {
        md << "... (" << a.history.events.size() << " in all)";
        break;
      }
      md << (shown > 1 ? "; " : "") << fields::name(e.type) << " of an " << fields::letter(e.kind) << "-band at "
         << num(e.position * 100, "%.1f") << " cm, rotation " << num(e.rotations, "%.2f");
    }
    if (a.history.events.empty()) md << "none";
    md << "\n";
  } else if (file == "power_spectrum.png") {
    md << "  - strongest line: frequency " << num(o.line.frequency, "%.4g") << " per rotation (period "
       << num(o.period_rotations, "%.4g") << " rotations), wavenumber " << num(o.line.wavenumber, "%.4g")
       << " 1/m, " << num(o.line.ratio) << " x its background\n"
       << "  - p = " << num(o.significance.p_value) << " against " << o.significance.surrogates
       << " surrogates; significant at alpha = " << num(o.alpha) << " (the false-positive rate): "
       << (o.oscillating ? "yes, oscillating" : "no") << "\n"
       << "  - window: rotations " << num(o.from_rotations) << " to " << num(o.to_rotations) << "\n";
  } else if (file == "partial_spectra.png") {
    md << "  - Delta_left / Delta_right: period " << num(o.period_partials_rotations, "%.4g")
       << " rotations, phase left - right " << num(o.phase_left_right_rad, "%.3f") << " rad (pi = out of phase)\n"
       << "  - S-bands (" << tracks(o.small.tracks) << "): position amplitude " << num(o.small.position_amplitude * 1e3)
       << " mm, width amplitude " << num(o.small.width_amplitude * 1e3) << " mm; oscillates: " << o.small.oscillates
       << "\n  - L-bands (" << tracks(o.large.tracks) << "): position amplitude " << num(o.large.position_amplitude * 1e3)
       << " mm, width amplitude " << num(o.large.width_amplitude * 1e3) << " mm; oscillates: " << o.large.oscillates
       << "\n";
  } else if (file == "core_fraction.png" && a.core) {
    md << "  - threshold " << num(a.core->threshold) << "; "
       << (a.core->any_whole ? "overall core loss (every L-band's central minimum at or below it to the end) at rotation " +
                                   num(a.core->loss_rotations)
                             : std::string("no L-band's central minimum was ever above it: no core line through an L-band"))
       << "\n";
    // Bands that flicker for a few frames are noise at the detection threshold; list the lasting ones.
    const std::size_t lasting = std::max<std::size_t>(2, a.fields.small.n_t() / 10);
    const bool any = std::any_of(a.core->bands.begin(), a.core->bands.end(),
                                 [&](const auto& b) { return b.had_core && b.rotations.size() >= lasting; });
    md << "  - L-bands that had a core and lasted at least " << lasting << " frames:" << (any ? "" : " none") << "\n";
    for (const auto& b : a.core->bands)
      if (b.had_core && b.rotations.size() >= lasting)
        md << "    - L-band track " << b.track << " (rotations " << num(b.rotations.front()) << " to "
           << num(b.rotations.back()) << "): "
           << (std::isnan(b.loss_rotations) ? std::string("its core's central minimum stayed above the threshold to the end")
                                             : "core lost (central minimum) at rotation " + num(b.loss_rotations))
           << "; from its mean: " << (std::isnan(b.mean_loss_rotations) ? std::string("kept") : "lost at rotation " + num(b.mean_loss_rotations))
           << "\n";
  } else if (file == "large_by_origin.png" && a.tracking) {
    tracking_lines(md, *a.tracking);
    if (a.small_tracking) tracking_lines(md, *a.small_tracking);
  }
}

}  // namespace

std::string report_markdown(const std::string& run_path, const fields::RunAnalysis& a, const std::vector<Figure>& figures,
                            const std::string& xdmf_name, const std::string& coupling) {
  std::ostringstream md;
  const auto& f = a.fields.small;
  md << "# drumseg report: " << run_path << "\n\n"
     << f.n_t() << " frames (rotations " << num(f.rotations.front()) << " to " << num(f.rotations.back()) << ") x "
     << f.n_z() << " slices over l = " << num(f.length * 100) << " cm; " << a.snapshots.size() << " snapshots. "
     << "Definitions and thresholds: docs/analysis.md.\n\n";
  for (const Figure& fig : figures) {
    if (fig.drawn) {
      md << "## " << fig.title << "\n\n![" << fig.title << "](" << fig.file << ")\n\n";
      numbers_for(md, fig.file, a);
      md << "\n";
    } else {
      md << "## " << fig.title << "\n\nNot drawn: " << fig.why_not << "\n\n";
    }
  }
  md << coupling;
  md << "## ParaView\n\nOpen `./" << xdmf_name << "` with the reader ParaView picks for it (Xdmf3ReaderS; keep `"
     << xdmf_name << ".h5` and the run file where they are): each time step holds the snapshot's grains as points "
     << "(radius, species, label, id, velocity) and the slice fields on a z x rotations grid.\n";
  return md.str();
}

std::string coupling_markdown(const std::vector<FitSection>& fits, const Choice& choice,
                              const std::vector<PredictedCount>& predictions, const Figure& prediction_figure,
                              const std::optional<coupling::CompareTable>& table) {
  std::ostringstream md;
  for (const FitSection& s : fits) {
    const auto& f = s.fit;
    md << "## " << s.figure.title << "\n\n";
    if (s.figure.drawn) md << "![" << s.figure.title << "](" << s.figure.file << ")\n\n";
    else md << "Not drawn: " << s.figure.why_not << "\n\n";
    md << "  - window: rotations " << num(f.from_rotations) << " to " << num(f.to_rotations) << ", held out "
       << num(f.holdout_from_rotations) << " to " << num(f.holdout_to_rotations) << "; " << f.observations
       << " residuals, rms misfit " << num(f.misfit) << ", held-out rms " << num(f.holdout_error) << "; "
       << (f.converged ? "converged" : "NOT converged") << " in " << f.iterations << " iterations\n";
    md << "  - fitted (2-sigma " << f.interval_method << " interval, - where open): ";
    for (std::size_t i = 0; i < f.fitted.size(); ++i)
      md << (i ? ", " : "") << f.fitted[i] << " = " << num(f.values[i], "%.4g") << " +- " << num(f.stderrs[i], "%.2g") << " ["
         << (std::isnan(f.lower[i]) ? "-" : num(f.lower[i], "%.3g")) << ", "
         << (std::isnan(f.upper[i]) ? "-" : num(f.upper[i], "%.3g")) << "] " << f.status[i];
    if (f.fitted.empty()) md << "none";
    md << "\n  - " << (f.dynamics_determined() ? "the data determine its dynamics" : f.undetermined_reason() + ": no forecast")
       << "; noise: " << f.noise_model << ", residuals " << num(f.noise_scale) << " of it, frames' correlation "
       << num(f.frame_correlation) << "\n\n";
  }
  if (!fits.empty()) {
    std::vector<const coupling::FitRecord*> order;
    for (const FitSection& s : fits) order.push_back(&s.fit);
    // Converged fits ranked by AIC; the others after them, unranked, as `select` treats them.
    std::stable_sort(order.begin(), order.end(), [](const auto* x, const auto* y) {
      return x->converged != y->converged ? x->converged : x->aic < y->aic;
    });
    md << "## Ranking of the fitted models\n\nBy AIC of the small-grain field on the fit window (lowest first; the same "
       << "observations for every model), converged fits only; the held-out error is the rms "
       << "residual on the later window the fit did not see.\n\n| rank | model | AIC | BIC | rms misfit | held-out rms | "
       << "parameters fitted | dynamics |\n|---|---|---|---|---|---|---|---|\n";
    for (std::size_t k = 0; k < order.size(); ++k) {
      const coupling::FitRecord& f = *order[k];
      md << "| " << (f.converged ? std::to_string(k + 1) : "-") << " | " << f.model
         << (k == 0 && f.converged ? " (lowest AIC)" : "") << (f.model == choice.model ? " (chosen)" : "")
         << (f.converged ? "" : " (NOT converged: not ranked)") << " | " << num(f.aic, "%.5g") << " | " << num(f.bic, "%.5g")
         << " | " << num(f.misfit) << " | " << num(f.holdout_error) << " | " << f.fitted.size() << " | "
         << (f.dynamics_determined() ? "determined" : "not determined") << " |\n";
    }
    md << "\n";
    if (!choice.model.empty())
      md << "`drumseg select` chose **" << choice.model << "**: " << choice.reason
         << " (its AIC is on the small-grain field alone, the data every model predicts).\n\n";
  }
  if (!predictions.empty()) {
    md << "## " << prediction_figure.title << "\n\n![" << prediction_figure.title << "](" << prediction_figure.file
       << ")\n\n";
    for (const PredictedCount& p : predictions)
      md << "  - " << p.model << (p.forecast ? "" : " (NOT a forecast: its fit did not determine the dynamics)") << ": rotations " << num(p.rotations.front(), "%.6g") << " to " << num(p.rotations.back(), "%.6g") << ", N from "
         << num(p.count.front()) << " to " << num(p.count.back()) << "; law " << p.law.formula() << " ("
         << coupling::law_name(p.law.kind) << ", rms " << num(p.law.rms) << " bands); "
         << (p.arrested ? "arrest at rotation " + num(p.arrest_rotations, "%.6g") : std::string("no arrest within the prediction"))
         << "\n";
    md << "\n";
  }
  if (table) md << "## Particle vs continuum\n\nDefinitions: docs/coupling.md (\"Comparison\") and docs/analysis.md.\n\n"
                << table->markdown() << "\n";
  return md.str();
}

}  // namespace drumseg::apps
