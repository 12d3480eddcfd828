#include "apps/report_figures.hpp"

#include "apps/figures.hpp"
#include "apps/plot_kit.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <unordered_map>
#include <vector>

namespace drumseg::apps {

using namespace plot;

void plot_binary_space_time(const fields::RunAnalysis& a, const std::string& png) {
  const auto& f = a.fields.small;
  const auto pixels = fields::binary_space_time(f);
  const std::vector<double> v(pixels.begin(), pixels.end());
  auto pls = page(png, 700, 800);
  grey_map(*pls);
  space_time_axes(*pls, f);
  draw_image(*pls, f, v, 0, 1);
  pls->col0(ink);
  pls->box("bcnst", 0, 0, "bcnstv", 0, 0);
  pls->lab("z [cm]", "t [rotations]", "");
  pls->mtex("t", 1.0, 0.5, 0.5, "black: more small grains than the frame's mean per slice");
}

void plot_grey_space_time(const fields::RunAnalysis& a, const std::string& png) {
  const auto& f = a.fields.small;
  // c_s relative to the frame's mean, so that counts and concentrations share one scale.
  std::vector<double> v(f.values.size());
  double hi = 0;
  for (std::size_t i = 0; i < f.n_t(); ++i) {
    const auto r = f.row(i);
    const double mean = std::accumulate(r.begin(), r.end(), 0.0) / static_cast<double>(r.size());
    for (std::size_t j = 0; j < f.n_z(); ++j) {
      v[i * f.n_z() + j] = mean > 0 ? r[j] / mean : 0;
      hi = std::max(hi, v[i * f.n_z() + j]);
    }
  }
  auto pls = page(png, 760, 800);
  grey_map(*pls);
  space_time_axes(*pls, f);
  draw_image(*pls, f, v, 0, hi);
  pls->col0(ink);
  pls->box("bcnst", 0, 0, "bcnstv", 0, 0);
  pls->lab("z [cm]", "t [rotations]", "");
  pls->mtex("t", 1.0, 0.5, 0.5, "small-grain concentration c#ds#u(z, t)");
  grey_bar(*pls, 0, hi, "c#ds#u / mean");
}

void plot_segregation(const fields::RunAnalysis& a, const std::string& png) {
  const auto& r = a.fields.small.rotations;
  const auto& s = a.segregation;
  double hi = 0;
  for (const auto* v : {&s.total, &s.left, &s.right}) hi = std::max(hi, *std::max_element(v->begin(), v->end()));
  auto pls = page(png);
  frame_axes(*pls, r.front(), r.back(), 0, std::max(0.1, 1.1 * hi), "t [rotations]", "segregation");
  plot_series(*pls, r, s.left, series(0));
  plot_series(*pls, r, s.right, series(1));
  plot_series(*pls, r, s.total, ink);
  std::vector<std::pair<std::string, int>> legend = {
      {"#gD#dseg#u (whole drum)", ink}, {"#gD#dleft#u [0, l/2]", series(0)}, {"#gD#dright#u [l/2, l]", series(1)}};
  if (a.floor) {
    pls->lsty(2);
    plot_series(*pls, r, a.floor->total, ink);
    pls->lsty(1);
    legend.push_back({"dashed: a random mixture's #gD#dseg#u (noise floor)", ink});
  }
  top_legend(*pls, legend);
}

void plot_power_spectrum(const fields::RunAnalysis& a, const std::string& png) {
  const auto& o = a.oscillation;
  const auto& s = o.spectrum;
  // Rows in increasing frequency (FFT order shifted), log10 of the power.
  std::vector<std::size_t> order(s.n_t);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return s.frequency[x] < s.frequency[y]; });
  double lo = INFINITY, hi = -INFINITY;
  std::vector<std::vector<PLFLT>> columns(s.n_k, std::vector<PLFLT>(s.n_t));
  for (std::size_t j = 0; j < s.n_k; ++j)
    for (std::size_t i = 0; i < s.n_t; ++i) {
      const double v = std::log10(std::max(s.at(order[i], j), 1e-300));
      columns[j][i] = v;
      hi = std::max(hi, v);
    }
  lo = hi - 6;  // six decades below the strongest bin
  std::vector<const PLFLT*> rows;
  for (auto& c : columns) {
    for (PLFLT& v : c) v = std::max(v, lo);  // PLplot leaves values below the range blank
    rows.push_back(c.data());
  }
  const double df = s.frequency[1], dk = s.wavenumber.size() > 1 ? s.wavenumber[1] : 1;
  const double f0 = s.frequency[order.front()] - df / 2, f1 = s.frequency[order.back()] + df / 2;
  const double k1 = s.wavenumber.back() + dk / 2;
  // Zoom on the frequencies around the line: four times its frequency, at least 1 per rotation.
  const double shown = std::min(f1, std::max(1.0, 4 * std::abs(o.line.frequency)));
  auto pls = page(png, 800, 800);
  grey_map(*pls);
  pls->vpor(0.13, 0.84, 0.1, 0.88);
  pls->wind(-dk / 2, k1, -shown, shown);
  pls->image(rows.data(), static_cast<PLINT>(s.n_k), static_cast<PLINT>(s.n_t), -dk / 2, k1, f0, f1, lo, hi, -dk / 2,
             k1, -shown, shown);
  pls->col0(ink);
  pls->box("bcnst", 0, 0, "bcnstv", 0, 0);
  pls->lab("wavenumber k [1/m]", "frequency #gw/2#gp [1/rotation]", "");
  // The line: a red ring three bins wide around its bin.
  pls->col0(series(3));
  pls->width(3);
  pls->arc(o.line.wavenumber, o.line.frequency, 1.5 * dk, 3 * df, 0, 360, 0, false);
  pls->width(1);
  std::string title = "strongest line: period " + fixed(o.period_rotations, 1) + " rot, p = " +
                      fixed(o.significance.p_value, 3) + (o.oscillating ? ", significant" : ", not significant");
  pls->col0(ink);
  pls->mtex("t", 1.0, 0.5, 0.5, title.c_str());
  grey_bar(*pls, lo, hi, "log#d10#u power");
}

void plot_partial_spectra(const fields::RunAnalysis& a, const std::string& png) {
  const auto& o = a.oscillation;
  std::vector<double> left, right;
  double hi = -INFINITY;
  for (std::size_t m = 0; m < o.left.power.size(); ++m) {
    left.push_back(std::log10(std::max(o.left.power[m], 1e-300)));
    right.push_back(std::log10(std::max(o.right.power[m], 1e-300)));
    hi = std::max({hi, left.back(), right.back()});
  }
  auto pls = page(png);
  frame_axes(*pls, 0, o.left.frequency.back(), hi - 6, hi + 0.3, "frequency [1/rotation]", "log#d10#u power");
  plot_series(*pls, o.left.frequency, left, series(0));
  plot_series(*pls, o.right.frequency, right, series(1));
  vertical_line(*pls, o.left.frequency[o.partial_bin], hi - 6, hi + 0.3, series(3), 2);
  top_legend(*pls, {{"#gD#dleft#u", series(0)}, {"#gD#dright#u", series(1)},
                    {"phase left - right " + fixed(o.phase_left_right_rad, 2) + " rad", series(3)}});
}

void plot_band_count(const fields::RunAnalysis& a, const std::string& png) {
  const auto& r = a.fields.small.rotations;
  const auto& c = a.coarsening;
  const auto as_double = [](const std::vector<int>& v) { return std::vector<double>(v.begin(), v.end()); };
  const double top = *std::max_element(c.count.begin(), c.count.end()) + 1;
  auto pls = page(png);
  frame_axes(*pls, r.front(), r.back(), 0, top, "t [rotations]", "number of bands");
  plot_series(*pls, r, as_double(c.count_small), series(0));
  plot_series(*pls, r, as_double(c.count_large), series(1));
  plot_series(*pls, r, as_double(c.count), ink);
  vertical_line(*pls, c.arrest_rotations, 0, top, series(3), 2);
  top_legend(*pls, {{"N (all bands)", ink}, {"S-bands", series(0)}, {"L-bands", series(1)},
                    {std::string(c.arrested ? "arrest" : "still coarsening") + " at " + fixed(c.arrest_rotations, 1) +
                         " rot",
                     series(3)}});
}

void plot_core_fraction(const fields::RunAnalysis& a, const std::string& png) {
  const auto& core = *a.core;
  const auto& r = a.fields.small.rotations;
  auto pls = page(png);
  frame_axes(*pls, r.front(), r.back(), 0, 1, "t [rotations]", "small-grain volume fraction in the core");
  int k = 0;
  for (const auto& band : core.bands) {
    if (band.rotations.size() < 2) continue;
    plot_series(*pls, band.rotations, band.minimum, series(k));
    pls->lsty(3);
    plot_series(*pls, band.rotations, band.fraction, series(k++));
    pls->lsty(1);
  }
  PLFLT xs[2] = {r.front(), r.back()}, ys[2] = {core.threshold, core.threshold};
  pls->col0(ink);
  pls->lsty(2);
  pls->line(2, xs, ys);
  pls->lsty(1);
  const std::string loss = !core.any_whole ? "no L-band's central minimum ever above the threshold"
                            : std::isnan(core.loss_rotations) ? "no overall loss"
                                                              : "all cores lost at " + fixed(core.loss_rotations, 1) + " rot";
  top_legend(*pls, {{"a colour per L-band: solid its central minimum, dotted its mean", ink},
                    {"dashed: threshold " + fixed(core.threshold, 2), ink}, {loss + " (from the minima)", series(3)}});
}

void plot_drum_snapshot(const fields::RunAnalysis& a, const std::string& png) {
  const fields::Snapshot& s = a.snapshots.back();
  const double l = a.fields.small.length;
  // Seen from above the free surface: z along, x across; grains drawn bottom to top.
  std::vector<std::size_t> order(s.z.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return s.y[i] < s.y[j]; });
  double xmax = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i) xmax = std::max(xmax, std::abs(s.x[i]) + s.radius[i]);
  const double aspect = 2 * xmax / l;
  auto pls = page(png, 1000, std::max(360, static_cast<int>(900 * aspect) + 200));
  pls->vpas(0.08, 0.98, 0.12, 0.85, aspect);
  pls->wind(0, l * cm, -xmax * cm, xmax * cm);
  for (std::size_t i : order) {
    pls->col0(s.species[i] == 0 ? small_colour : large_colour);
    pls->arc(s.z[i] * cm, s.x[i] * cm, s.radius[i] * cm, s.radius[i] * cm, 0, 360, 0, true);
  }
  pls->col0(ink);
  pls->box("bcnst", 0, 0, "bcnstv", 0, 0);
  pls->lab("z [cm]", "x [cm]", "");
  const std::string title = "drum seen from above at rotation " + fixed(s.rotations, 1);
  pls->mtex("t", 0.6, 1.0, 1.0, title.c_str());
  top_legend(*pls, {{"small grains", small_colour}, {"large grains", large_colour}});
}

void plot_large_by_origin(const fields::RunAnalysis& a, const std::string& png) {
  const fields::Tracking& t = *a.tracking;
  const double l = a.fields.small.length;
  // The origin snapshot, one in the middle of the rest and the last, as in fig. 5a.
  std::vector<std::size_t> shown{a.origin_snapshot};
  if (a.snapshots.size() - a.origin_snapshot > 2) shown.push_back((a.origin_snapshot + a.snapshots.size()) / 2);
  if (a.snapshots.size() - a.origin_snapshot > 1) shown.push_back(a.snapshots.size() - 1);
  std::unordered_map<std::int64_t, int> origin;
  const fields::Snapshot& o = a.snapshots[a.origin_snapshot];
  for (std::size_t i = 0; i < o.id.size(); ++i)
    if (t.origin_of[i] >= 0) origin.emplace(o.id[i], t.origin_of[i]);
  double xmax = 0;
  for (double x : o.x) xmax = std::max(xmax, std::abs(x));
  xmax += 5e-3;
  // The panels keep their pixels; the page grows by a legend line per origin band above them.
  const int panels_height = 520 * static_cast<int>(shown.size()) + 80;
  const int height = panels_height + 42 * static_cast<int>(t.origin_bands.size());
  const double f = static_cast<double>(panels_height) / height;
  auto pls = page(png, 1200, height);
  const double h = 0.9 / static_cast<double>(shown.size());
  for (std::size_t p = 0; p < shown.size(); ++p) {
    const fields::Snapshot& s = a.snapshots[shown[p]];
    // To scale (round grains) inside the panel's share of the page.
    pls->vpas(0.08, 0.98, f * (0.92 - h * (static_cast<double>(p) + 1) + 0.07), f * (0.92 - h * static_cast<double>(p) - 0.03),
              2 * xmax / l);
    pls->wind(0, l * cm, -xmax * cm, xmax * cm);
    for (std::size_t i = 0; i < s.z.size(); ++i) {
      const auto found = origin.find(s.id[i]);
      if (s.species[i] != 1 || found == origin.end()) continue;
      pls->col0(series(found->second));
      pls->arc(s.z[i] * cm, s.x[i] * cm, s.radius[i] * cm, s.radius[i] * cm, 0, 360, 0, true);
    }
    pls->col0(ink);
    pls->box("bcnst", 0, 0, "bcnstv", 0, 0);
    pls->mtex("l", 3.0, 0.5, 0.5, "x [cm]");
    pls->mtex("t", 1.0, 0.0, 0.0, ("rotation " + fixed(s.rotations, 1)).c_str());
    if (p + 1 == shown.size()) pls->mtex("b", 3.2, 0.5, 0.5, "z [cm]");
  }
  pls->vpor(0.08, 0.98, f * 0.93, f * 0.95);
  pls->wind(0, 1, 0, 1);
  std::vector<std::pair<std::string, int>> legend;
  for (std::size_t k = 0; k < t.origin_bands.size(); ++k)
    legend.push_back({"L-band " + std::to_string(k + 1) + " at rotation " + fixed(t.origin_rotations, 1), series(static_cast<int>(k))});
  top_legend(*pls, legend);
}

}  // namespace drumseg::apps

namespace drumseg::apps {

namespace {

// Blue (negative) through white (zero) to red (positive), for signed fields.
void diverging_map(plstream& pls) {
  PLFLT pos[3] = {0, 0.5, 1}, r[3] = {0.15, 1, 0.8}, g[3] = {0.3, 1, 0.1}, b[3] = {0.8, 1, 0.1};
  pls.scmap1n(256);
  pls.scmap1l(true, 3, pos, r, g, b, nullptr);
}

// A colour bar at the viewport's x range [x0, x1] of the page.
void colour_bar(plstream& pls, double x0, double x1, double lo, double hi, const char* label, double label_offset) {
  pls.vpor(x0, x1, 0.12, 0.85);
  pls.wind(0, 1, lo, hi);
  std::vector<PLFLT> column(64);
  for (std::size_t i = 0; i < column.size(); ++i) column[i] = lo + (hi - lo) * static_cast<double>(i) / 63.0;
  const PLFLT* rows[2] = {column.data(), column.data()};
  pls.image(rows, 2, 64, 0, 1, lo, hi, lo, hi, 0, 1, lo, hi);
  pls.col0(ink);
  pls.box("bc", 0, 0, "bcmstv", 0, 0);
  pls.mtex("r", label_offset, 0.5, 0.5, label);
}

}  // namespace

void plot_fit(const coupling::FitRecord& fit, const std::string& png) {
  fields::SpaceTimeField f;
  f.length = fit.length;
  for (int i = 0; i < fit.cells; ++i) f.z.push_back((i + 0.5) * fit.length / fit.cells);
  f.rotations = fit.rotations;
  double lo = INFINITY, hi = -INFINITY, big = 0;
  for (const auto* v : {&fit.observed, &fit.fitted_field})
    for (double x : *v) lo = std::min(lo, x), hi = std::max(hi, x);
  for (double x : fit.residual) big = std::max(big, std::abs(x));
  if (!(hi > lo)) hi = lo + 1e-9;
  if (!(big > 0)) big = 1e-9;
  auto pls = page(png, 1500, 640);
  const std::string model_title = "model: " + fit.model;
  // A second title line over the model: a reader must not take an unconverged or undetermined fit for a result.
  const char* status = !fit.converged ? "NOT converged" : !fit.dynamics_determined() ? "dynamics not determined" : "";
  const struct {
    double x0, x1;
    const std::vector<double>* v;
    const char* title;
  } panels[3] = {{0.06, 0.27, &fit.observed, "DEM field, as fitted"},
                 {0.31, 0.52, &fit.fitted_field, model_title.c_str()},
                 {0.67, 0.87, &fit.residual, "residual"}};
  for (int k = 0; k < 3; ++k) {
    if (k < 2) grey_map(*pls);
    else diverging_map(*pls);
    pls->vpor(panels[k].x0, panels[k].x1, 0.12, 0.85);
    pls->wind(0, f.length * cm, f.rotations.front(), f.rotations.back());
    if (k < 2) draw_image(*pls, f, *panels[k].v, lo, hi);
    else draw_image(*pls, f, *panels[k].v, -big, big);
    pls->col0(ink);
    pls->box("bcnst", 0, 0, "bcnstv", 0, 0);
    pls->mtex("b", 3.0, 0.5, 0.5, "z [cm]");
    if (k == 0) pls->mtex("l", 3.5, 0.5, 0.5, "t [rotations]");
    pls->mtex("t", k == 1 && *status ? 2.2 : 1.0, 0.5, 0.5, panels[k].title);
    if (k == 1 && *status) pls->mtex("t", 1.0, 0.5, 0.5, status);
    if (k == 1) {
      grey_map(*pls);
      colour_bar(*pls, 0.535, 0.55, lo, hi, "c#ds#u", 3.6);
    }
  }
  colour_bar(*pls, 0.885, 0.9, -big, big, "residual", 4.6);
}

void plot_prediction(const fields::RunAnalysis& a, const std::vector<PredictedCount>& predictions, const std::string& png) {
  std::vector<double> dem_t, dem_n;
  const auto& r = a.fields.small.rotations;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (r[i] > 0) dem_t.push_back(std::log10(r[i])), dem_n.push_back(a.coarsening.count[i]);
  double t0 = dem_t.empty() ? 0 : dem_t.front(), t1 = dem_t.empty() ? 1 : dem_t.back(), top = 1;
  for (double n : dem_n) top = std::max(top, n);
  for (const auto& p : predictions) {
    t1 = std::max(t1, std::log10(p.rotations.back()));
    if (dem_t.empty()) t0 = std::log10(p.rotations.front());
    for (double n : p.count) top = std::max(top, n);
    for (double n : p.band_high) top = std::max(top, n);
  }
  top += 1;
  // Legend lines first: the frame leaves room above it for one line each.
  std::vector<std::pair<std::string, int>> legend{{"DEM (particle) N(t)", ink}};
  for (std::size_t k = 0; k < predictions.size(); ++k) {
    const auto& p = predictions[k];
    const int colour = series(static_cast<int>(k) + 1);
    const std::string name = p.forecast ? p.model : p.model + " (NOT a forecast)";
    legend.push_back({name + ": N(t); dashed: " + p.law.formula(), colour});
    legend.push_back({name + ": " + (p.arrested ? "arrest at " + fixed(p.arrest_rotations, 0) + " rot (vertical line)"
                                                   : std::string("no arrest by the end")),
                      colour});
    if (!p.band_rotations.empty())
      legend.push_back({name + ": dotted, the " + fixed(100 * p.band_level, 0) + " % band of N (draws with the counting noise)",
                        colour});
  }
  auto pls = page(png, 900, 720);
  pls->vpor(0.1, 0.95, 0.1, 0.88 - 0.035 * static_cast<double>(legend.size()));
  pls->wind(t0, t1, 0, top);
  pls->col0(ink);
  pls->box("bcnstl", 0, 0, "bcnstv", 0, 0);
  pls->lab("t [rotations]", "number of bands N", "");
  plot_series(*pls, dem_t, dem_n, ink);
  for (std::size_t k = 0; k < predictions.size(); ++k) {
    const auto& p = predictions[k];
    const int colour = series(static_cast<int>(k) + 1);
    std::vector<double> lt, law;
    for (double t : p.rotations) lt.push_back(std::log10(t));
    plot_series(*pls, lt, p.count, colour);
    for (double t : p.rotations) law.push_back(p.law.evaluate(t));
    pls->lsty(2);
    plot_series(*pls, std::vector<double>(lt.begin() + 1, lt.end()), std::vector<double>(law.begin() + 1, law.end()), colour);
    pls->lsty(1);
    if (p.arrested) vertical_line(*pls, std::log10(p.arrest_rotations), 0, top, colour, 3);
    std::vector<double> bt, lo, hi;
    for (std::size_t j = 0; j < p.band_rotations.size(); ++j)
      if (p.band_rotations[j] > 0)
        bt.push_back(std::log10(p.band_rotations[j])), lo.push_back(p.band_low[j]), hi.push_back(p.band_high[j]);
    pls->lsty(3);
    plot_series(*pls, bt, lo, colour);
    plot_series(*pls, bt, hi, colour);
    pls->lsty(1);
  }
  top_legend(*pls, legend, 1.0);  // clear of the frame: model names have descenders
}

}  // namespace drumseg::apps
