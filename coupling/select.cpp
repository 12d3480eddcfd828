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
  options.model = model;
  const auto m = continuum::make_model(model, continuum::Grid{obs.cells, obs.length});
  options.start.erase(std::remove_if(options.start.begin(), options.start.end(),
                                     [&](const auto& s) { return m->parameter_index(s.first) < 0; }),
                      options.start.end());
  try {
    c.fit = fit(obs, options);
  } catch (const std::exception& e) {
    c.error = e.what();
    return c;
  }
  c.ok = true;
  c.parameters = static_cast<int>(c.fit.fitted.size());
  for (double r : c.fit.residual)
    if (!std::isnan(r)) ++c.small_residuals;
  // Gaussian c_small residuals of one variance: AIC = n ln(RSS / n) + 2k, with k counting the
  // start profile too, as in the fit's own criterion.
  const double rss = c.fit.misfit * c.fit.misfit * static_cast<double>(c.small_residuals);
  const double n = static_cast<double>(c.small_residuals);
  c.aic_small = n * std::log(rss / n) + 2.0 * (c.parameters + obs.cells);
  return c;
}

}  // namespace

Selection select_model(const Observations& obs, const FitOptions& options, double margin) {
  Selection s;
  s.margin = margin;
  std::vector<Candidate> all;
  for (const std::string& model : continuum::model_names()) all.push_back(fit_candidate(obs, options, model));
  // The simplest first: fewest fitted parameters, then the registry's order (stable sort).
  std::vector<const Candidate*> by_size;
  for (const Candidate& c : all)
    if (c.ok) by_size.push_back(&c);
  std::stable_sort(by_size.begin(), by_size.end(), [](const Candidate* a, const Candidate* b) { return a->parameters < b->parameters; });
  const Candidate* chosen = nullptr;
  std::ostringstream why;
  for (const Candidate* c : by_size) {
    if (!chosen) {
      chosen = c;
      why << c->model << " is the simplest model that fitted";
      continue;
    }
    const bool better_aic = c->aic_small < chosen->aic_small - margin;
    const bool holdout_ok = !(c->fit.holdout_error > chosen->fit.holdout_error);
    if (better_aic && holdout_ok) {
      why.str("");
      why << c->model << " lowers the AIC on c_small by " << chosen->aic_small - c->aic_small << " (> " << margin
          << ") against " << chosen->model << " with a held-out error of " << c->fit.holdout_error << " (not worse than "
          << chosen->fit.holdout_error << ")";
      chosen = c;
    } else {
      why << "; " << c->model << (better_aic ? " has a lower AIC but a worse held-out error"
                                             : " does not lower the AIC on c_small by more than the margin");
    }
  }
  if (!chosen) {
    s.reason = "no model could be fitted";
    s.ranking = all;
    return s;
  }
  s.chosen = chosen->model;
  s.reason = why.str();
  std::vector<Candidate> ranked = all;
  std::stable_sort(ranked.begin(), ranked.end(), [&](const Candidate& a, const Candidate& b) {
    const auto key = [&](const Candidate& c) { return c.model == s.chosen ? 0 : c.ok ? 1 : 2; };
    if (key(a) != key(b)) return key(a) < key(b);
    return a.ok && b.ok && a.aic_small < b.aic_small;
  });
  s.ranking = ranked;
  return s;
}

std::string selection_json(const Selection& s) {
  std::ostringstream o;
  o << "{\"chosen\": " << (s.chosen.empty() ? "null" : "\"" + s.chosen + "\"") << ", \"reason\": \"" << s.reason
    << "\", \"aic_margin\": " << json_number(s.margin) << ", \"ranking\": [";
  for (std::size_t i = 0; i < s.ranking.size(); ++i) {
    const Candidate& c = s.ranking[i];
    o << (i ? ", " : "") << "{\"model\": \"" << c.model << "\"";
    if (!c.ok) {
      o << ", \"error\": \"" << c.error << "\", \"aic\": null, \"holdout_error\": null}";
      continue;
    }
    o << ", \"aic\": " << json_number(c.aic_small) << ", \"aic_fit\": " << json_number(c.fit.aic) << ", \"bic_fit\": "
      << json_number(c.fit.bic) << ", \"holdout_error\": " << json_number(c.fit.holdout_error) << ", \"misfit\": "
      << json_number(c.fit.misfit) << ", \"parameters\": " << c.parameters << ", \"converged\": "
      << (c.fit.converged ? "true" : "false") << "}";
  }
  o << "]}";
  return o.str();
}

void write_selection(fields::h5::File& run, const Selection& s) {
  for (const Candidate& c : s.ranking)
    if (c.ok) write_fit(run, c.fit);
  if (s.chosen.empty()) return;
  run.set_attr("/fits", "chosen", s.chosen);
  run.set_attr("/fits", "chosen_reason", s.reason);
}

std::string chosen_model(const fields::h5::File& run) {
  return run.exists("/fits") && run.has_attr("/fits", "chosen") ? run.attr_string("/fits", "chosen") : std::string{};
}

}  // namespace drumseg::coupling
