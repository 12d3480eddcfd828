#include "coupling/select.hpp"

#include "continuum/registry.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace drumseg::coupling {

namespace {

Candidate fit_candidate(const Observations& obs, FitOptions options, const std::string& model) {
  Candidate c;
  c.model = model;
  const bool frozen = model == kFrozen;
  options.model = frozen ? "cahn_hilliard" : model;
  const auto m = continuum::make_model(options.model, continuum::Grid{obs.cells, obs.length});
  options.start.erase(std::remove_if(options.start.begin(), options.start.end(),
                                     [&](const auto& s) { return m->parameter_index(s.first) < 0; }),
                      options.start.end());
  if (frozen) {
    options.fitted = std::vector<std::string>{};
    options.start.emplace_back("D0", 0.0);
  }
  try {
    c.fit = fit(obs, options);
  } catch (const std::exception& e) {
    c.error = e.what();
    return c;
  }
  if (frozen) c.fit.model = kFrozen;
  c.ok = true;
  c.parameters = static_cast<int>(c.fit.fitted.size());
  c.small_residuals = c.fit.criterion_observations;
  c.aic_small = c.fit.aic;
  return c;
}

// The chosen model's fit again, from its estimate, with profile intervals.
void profile_chosen(const Observations& obs, FitOptions options, Candidate& c) {
  options.model = c.model;
  options.profile = true;
  options.start.clear();
  for (std::size_t i = 0; i < c.fit.fitted.size(); ++i) options.start.emplace_back(c.fit.fitted[i], c.fit.values[i]);
  for (const auto& [name, value] : c.fit.parameters)
    if (std::find(c.fit.fitted.begin(), c.fit.fitted.end(), name) == c.fit.fitted.end()) options.start.emplace_back(name, value);
  try {
    FitRecord again = fit(obs, options);
    if (again.converged) c.fit = std::move(again);
  } catch (const std::exception&) {
    // Keeps the curvature intervals of the first fit.
  }
}

}  // namespace

Selection select_model(const Observations& obs, const FitOptions& options, std::optional<double> given) {
  Selection s;
  if (given) {
    s.margin = *given;
    s.margin_source = "given";
  } else {
    const CalibratedMargin c = calibrated_margin(obs.cells, static_cast<int>(resolve_window(obs, options).frames.size()),
                                                 obs.small.noise / obs.phi_amp);
    s.margin = c.margin;
    s.margin_source = c.source;
  }
  const double margin = s.margin;  // leaving the baseline
  FitOptions ranking_options = options;
  ranking_options.profile = false;
  std::vector<Candidate> all{fit_candidate(obs, ranking_options, kFrozen)};
  for (const std::string& model : continuum::model_names()) all.push_back(fit_candidate(obs, ranking_options, model));
  // The simplest first: fewest fitted parameters, then the registry's order (stable sort).
  std::vector<Candidate*> by_size;
  for (Candidate& c : all)
    if (c.eligible()) by_size.push_back(&c);
  std::stable_sort(by_size.begin(), by_size.end(), [](const Candidate* a, const Candidate* b) { return a->parameters < b->parameters; });
  for (const Candidate* c : by_size)
    if (c->small_residuals != by_size.front()->small_residuals)
      throw std::logic_error("select: the candidates' criteria are not of the same observations");
  Candidate* chosen = nullptr;
  std::ostringstream why;
  for (Candidate* c : by_size) {
    if (!chosen) {
      chosen = c;
      why << c->model << " is the simplest model that fitted and converged";
      continue;
    }
    const double needed = chosen->model == kFrozen ? margin : kModelMargin;
    const bool better_aic = c->aic_small < chosen->aic_small - needed;
    const bool holdout_ok = !(c->fit.holdout_error > chosen->fit.holdout_error);
    if (better_aic && holdout_ok) {
      why.str("");
      why << c->model << " lowers the AIC on c_small by " << chosen->aic_small - c->aic_small << " (> " << needed
          << ") against " << chosen->model << " with a held-out error of " << c->fit.holdout_error << " (not worse than "
          << chosen->fit.holdout_error << ")";
      chosen = c;
    } else {
      why << "; " << c->model << (better_aic ? " has a lower AIC but a worse held-out error"
                                             : " does not lower the AIC on c_small by more than the margin");
    }
  }
  for (const Candidate& c : all)
    if (c.ok && !c.fit.converged) why << "; " << c.model << " is not ranked: its fit did not converge";
  if (!chosen) {
    s.reason = "no model could be fitted to convergence";
    s.ranking = all;
    return s;
  }
  if (options.profile && chosen->model != kFrozen) profile_chosen(obs, options, *chosen);
  s.chosen = chosen->model;
  s.reason = why.str();
  std::vector<Candidate> ranked = all;
  std::stable_sort(ranked.begin(), ranked.end(), [&](const Candidate& a, const Candidate& b) {
    const auto key = [&](const Candidate& c) { return c.model == s.chosen ? 0 : c.eligible() ? 1 : c.ok ? 2 : 3; };
    if (key(a) != key(b)) return key(a) < key(b);
    return a.eligible() && b.eligible() && a.aic_small < b.aic_small;
  });
  s.ranking = ranked;
  return s;
}

std::string selection_json(const Selection& s) {
  std::ostringstream o;
  o << "{\"chosen\": " << (s.chosen.empty() ? "null" : "\"" + s.chosen + "\"") << ", \"reason\": \"" << s.reason
    << "\", \"aic_margin\": " << json_number(s.margin) << ", \"margin_source\": \"" << s.margin_source
    << "\", \"ranking\": [";
  for (std::size_t i = 0; i < s.ranking.size(); ++i) {
    const Candidate& c = s.ranking[i];
    o << (i ? ", " : "") << "{\"model\": \"" << c.model << "\"";
    if (!c.ok) {
      o << ", \"error\": \"" << c.error << "\", \"aic\": null, \"holdout_error\": null}";
      continue;
    }
    o << ", \"aic\": " << json_number(c.aic_small) << ", \"bic\": " << json_number(c.fit.bic)
      << ", \"criterion_observations\": " << c.small_residuals << ", \"holdout_error\": " << json_number(c.fit.holdout_error)
      << ", \"misfit\": " << json_number(c.fit.misfit) << ", \"parameters\": " << c.parameters << ", \"converged\": "
      << (c.fit.converged ? "true" : "false") << ", \"ranked\": " << (c.eligible() ? "true" : "false")
      << ", \"dynamics_determined\": " << (c.fit.dynamics_determined() ? "true" : "false") << "}";
  }
  o << "]}";
  return o.str();
}

void write_selection(fields::h5::File& run, const Selection& s) {
  for (const Candidate& c : s.ranking)
    if (c.ok && c.model != kFrozen) write_fit(run, c.fit);
  if (s.chosen.empty()) return;
  run.set_attr("/fits", "chosen", s.chosen);
  run.set_attr("/fits", "chosen_reason", s.reason);
}

std::string chosen_model(const fields::h5::File& run) {
  return run.exists("/fits") && run.has_attr("/fits", "chosen") ? run.attr_string("/fits", "chosen") : std::string{};
}

}  // namespace drumseg::coupling
