#include "coupling/compare.hpp"

#include "coupling/fit_record.hpp"
#include "coupling/predict.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace drumseg::coupling {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.5g", v);
  return buf;
}

Cell value(double v, const std::string& suffix = "") { return {true, {v}, num(v) + suffix}; }
Cell missing(const std::string& why) { return {false, {}, "n/a (" + why + ")"}; }

Cell list(const std::vector<double>& v) {
  Cell c{true, v, ""};
  if (v.empty()) c.text = "none";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i == 8) {
      c.text += ", ... (" + std::to_string(v.size()) + " in all)";
      break;
    }
    c.text += (i ? ", " : "") + num(v[i]);
  }
  return c;
}

std::vector<double> merging_times(const FieldAnalysis& a) {
  std::vector<double> t;
  for (const auto& e : a.history.events)
    if (e.type == fields::EventType::merging) t.push_back(e.rotations);
  return t;
}

// What one picture says, row by row; `early` covers the DEM's time (birth), `late` the rest.
struct Picture {
  const fields::RunFields* early_fields = nullptr;
  const FieldAnalysis* early = nullptr;
  std::string no_early;
  const fields::RunFields* late_fields = nullptr;
  const FieldAnalysis* late = nullptr;
  std::string no_late;
  std::string core_absent;  // why there is no core field
};

const char* const kNoBand = "no band stands out from the counting noise";

std::vector<Cell> column(const Picture& p) {
  std::vector<Cell> cells;
  const auto& r_late = p.late_fields ? p.late_fields->small.rotations : std::vector<double>{};
  // Rotations covered: the fit window, then the prediction (one span for the DEM).
  {
    std::vector<double> span;
    std::string text;
    std::vector<const fields::RunFields*> parts{p.early_fields};
    if (p.late_fields != p.early_fields) parts.push_back(p.late_fields);
    for (const fields::RunFields* f : parts) {
      if (!f) continue;
      span.push_back(f->small.rotations.front());
      span.push_back(f->small.rotations.back());
      text += (text.empty() ? "" : " and ") + num(f->small.rotations.front()) + " to " + num(f->small.rotations.back());
    }
    cells.push_back(span.empty() ? missing(p.no_late) : Cell{true, span, text});
  }
  if (p.early) {
    if (const auto b = birth_frame(*p.early)) {
      cells.push_back(value(p.early_fields->small.rotations[*b]));
      cells.push_back(value(p.early->coarsening.count[*b]));
    } else {
      cells.push_back(missing(kNoBand));
      cells.push_back(missing(kNoBand));
    }
  } else {
    cells.push_back(missing(p.no_early));
    cells.push_back(missing(p.no_early));
  }
  {
    std::vector<double> t = p.early ? merging_times(*p.early) : std::vector<double>{};
    if (p.late && p.late != p.early) {
      const auto more = merging_times(*p.late);
      t.insert(t.end(), more.begin(), more.end());
    }
    cells.push_back(p.early || p.late ? list(t) : missing(p.no_late));
  }
  if (!p.late) {
    for (int k = 0; k < 4; ++k) cells.push_back(missing(p.no_late));
    return cells;
  }
  const auto& c = p.late->coarsening;
  if (std::all_of(c.count.begin(), c.count.end(), [](int n) { return n == 0; }))
    cells.push_back(missing(kNoBand));
  else if (c.arrested)
    cells.push_back(value(c.arrest_rotations));
  else
    cells.push_back(missing("still coarsening at rotation " + num(r_late.back()) +
                            (std::isnan(c.last_change_rotations) ? std::string(", N never changed")
                                                                 : ", last change of N at " + num(c.last_change_rotations))));
  if (!p.late->core)
    cells.push_back(missing(p.core_absent));
  else if (!p.late->core->any_core)
    cells.push_back(missing("no L-band ever had a core"));
  else if (!p.late->core->any_whole)
    cells.push_back(missing("no L-band's core ever whole: its central minimum at most " + num(p.late->core->strongest_minimum) +
                            ", the threshold " + num(p.late->core->threshold)));
  else if (std::isnan(p.late->core->loss_rotations))
    cells.push_back(missing("an L-band keeps its core to rotation " + num(r_late.back())));
  else
    cells.push_back(value(p.late->core->loss_rotations));
  cells.push_back(value(c.count.back(), " at rotation " + num(r_late.back())));
  if (!p.late->oscillation)
    cells.push_back(missing(p.late->no_oscillation));
  else if (!p.late->oscillation->oscillating)
    cells.push_back(missing("no significant line, p = " + num(p.late->oscillation->significance.p_value)));
  else
    cells.push_back(value(p.late->oscillation->period_rotations));
  return cells;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out;
}

fields::RunFields fitted_fields(const FitRecord& fit, double mixed_small_fraction) {
  fields::RunFields f;
  f.small.length = fit.length;
  const double dz = fit.length / fit.cells;
  for (int i = 0; i < fit.cells; ++i) f.small.z.push_back((i + 0.5) * dz);
  f.small.rotations = fit.rotations;
  f.small.values = fit.fitted_field;
  f.small.check(("/fits/" + fit.model + "/fitted_field").c_str());
  f.mixed_small_fraction = mixed_small_fraction;
  return f;
}

}  // namespace

std::optional<std::size_t> birth_frame(const FieldAnalysis& a) {
  const auto& s = a.segregation.total;
  const auto& n = a.coarsening.count;
  const double half = 0.5 * s.back();
  std::size_t frame = 0;
  while (frame + 1 < s.size() && s[frame] < half) ++frame;
  while (frame < n.size() && n[frame] == 0) ++frame;
  if (frame == n.size()) return std::nullopt;
  return frame;
}

FieldAnalysis analyse_field(const fields::RunFields& f, const CompareOptions& o, std::size_t oscillation_frames) {
  FieldAnalysis a;
  const fields::SpaceTimeField& c = f.small;
  a.segregation = fields::segregation_series(c);
  a.bands = fields::band_frames(f, o.oscillation.bands);
  a.history = fields::follow_bands(a.bands, c.rotations);
  a.coarsening = fields::coarsening(a.bands, c.rotations, a.segregation.total, o.coarsening);
  if (f.core) {
    const double threshold = std::isnan(o.core_threshold) ? f.mixed_small_fraction : o.core_threshold;
    a.core = fields::radial_core(a.bands, a.history, *f.core, threshold);
  }
  const std::size_t n = oscillation_frames == 0 ? c.n_t() : std::min(oscillation_frames, c.n_t());
  try {
    a.oscillation = fields::analyse_oscillation(n == c.n_t() ? c : fields::frames_between(c, c.rotations.front(), c.rotations[n - 1]),
                                                o.oscillation);
  } catch (const std::invalid_argument& e) {
    a.no_oscillation = e.what();
  }
  return a;
}

CompareTable compare_run(const fields::h5::File& run, const CompareOptions& options,
                         const std::function<void(const std::string&)>& progress) {
  const auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  CompareTable t;
  t.rows = {{"rotations covered", "rotations", {}},
            {"band birth (Delta_seg at half its final value, a band standing out)", "rotation", {}},
            {"bands at birth", "bands", {}},
            {"merging times", "rotations", {}},
            {"coarsening arrest", "rotation", {}},
            {"radial-core loss", "rotation", {}},
            {"final band count", "bands", {}},
            {"oscillation period", "rotations", {}}};
  const auto add = [&](const std::string& name, const std::vector<Cell>& cells) {
    t.columns.push_back(name);
    for (std::size_t r = 0; r < t.rows.size(); ++r) t.rows[r].cells.push_back(cells.at(r));
  };
  say("particle picture (/fields)");
  const fields::RunFields dem = fields::read_run_fields(run);
  const FieldAnalysis dem_a = analyse_field(dem, options);
  Picture p{&dem, &dem_a, "", &dem, &dem_a, "", "the run file has no core counts"};
  add("particle (DEM)", column(p));
  for (const std::string& model : predicted_models(run)) {
    say("continuum picture of " + model);
    std::size_t uniform = 0;
    const fields::RunFields late = read_prediction_fields(run, model, &uniform);
    const FieldAnalysis late_a = analyse_field(late, options, uniform);
    Picture q{nullptr, nullptr, "", &late, &late_a, "", "the model has no core field"};
    std::optional<fields::RunFields> early;
    std::optional<FieldAnalysis> early_a;
    if (!run.exists("/fits/" + model)) {
      q.no_early = "no fit of " + model + " in the run file";
    } else {
      const FitRecord fit = read_fit(run, model);
      if (fit.fitted_field.empty() || fit.rotations.size() < 2) {
        q.no_early = "the fit record of " + model + " holds no fitted field";
      } else {
        early = fitted_fields(fit, dem.mixed_small_fraction);
        early_a = analyse_field(*early, options);
        q.early_fields = &*early;
        q.early = &*early_a;
      }
    }
    // A prediction forced from a fit that did not determine its dynamics says so in its column.
    const std::string g = "/predictions/" + model;
    const bool forecast = !run.has_attr(g, "forecast") || run.attr_int(g, "forecast") != 0;
    add(forecast ? model : model + " (not a forecast)", column(q));
  }
  return t;
}

std::string CompareTable::markdown() const {
  std::ostringstream md;
  md << "| quantity |";
  for (const auto& c : columns) md << " " << c << " |";
  md << "\n|---|";
  for (std::size_t k = 0; k < columns.size(); ++k) md << "---|";
  md << "\n";
  for (const auto& r : rows) {
    md << "| " << r.quantity << " [" << r.unit << "] |";
    for (const auto& c : r.cells) md << " " << c.text << " |";
    md << "\n";
  }
  return md.str();
}

std::string CompareTable::text() const {
  std::size_t first = 0;
  std::vector<std::size_t> width(columns.size());
  for (const auto& r : rows) first = std::max(first, r.quantity.size() + r.unit.size() + 3);
  for (std::size_t k = 0; k < columns.size(); ++k) {
    width[k] = columns[k].size();
    for (const auto& r : rows) width[k] = std::max(width[k], r.cells[k].text.size());
  }
  std::ostringstream out;
  const auto pad = [](const std::string& s, std::size_t w) { return s + std::string(w > s.size() ? w - s.size() : 0, ' '); };
  out << pad("", first);
  for (std::size_t k = 0; k < columns.size(); ++k) out << "  " << pad(columns[k], width[k]);
  out << "\n";
  for (const auto& r : rows) {
    out << pad(r.quantity + " [" + r.unit + "]", first);
    for (std::size_t k = 0; k < columns.size(); ++k) out << "  " << pad(r.cells[k].text, width[k]);
    out << "\n";
  }
  return out.str();
}

std::string CompareTable::json() const {
  std::ostringstream j;
  j.precision(10);
  j << "{\"columns\": [";
  for (std::size_t k = 0; k < columns.size(); ++k) j << (k ? ", " : "") << '"' << escape(columns[k]) << '"';
  j << "], \"rows\": [";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    j << (r ? ", " : "") << "{\"quantity\": \"" << escape(rows[r].quantity) << "\", \"unit\": \"" << escape(rows[r].unit)
      << "\", \"cells\": [";
    for (std::size_t k = 0; k < rows[r].cells.size(); ++k) {
      const Cell& c = rows[r].cells[k];
      j << (k ? ", " : "") << "{\"available\": " << (c.available ? "true" : "false") << ", \"values\": [";
      for (std::size_t i = 0; i < c.numbers.size(); ++i) j << (i ? ", " : "") << c.numbers[i];
      j << "], \"text\": \"" << escape(c.text) << "\"}";
    }
    j << "]}";
  }
  j << "]}";
  return j.str();
}

}  // namespace drumseg::coupling
