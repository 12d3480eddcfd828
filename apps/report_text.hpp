// report.md: the figures of `drumseg report` and the numbers they show.
#pragma once

#include "apps/report_figures.hpp"
#include "coupling/compare.hpp"
#include "coupling/fit_record.hpp"
#include "fields/run_analysis.hpp"

#include <optional>

#include <string>
#include <vector>

namespace drumseg::apps {

struct Figure {
  std::string file, title;
  bool drawn = true;
  std::string why_not;  // when not drawn
};

// `coupling` (the sections below) goes after the field figures.
std::string report_markdown(const std::string& run_path, const fields::RunAnalysis& a, const std::vector<Figure>& figures,
                            const std::string& xdmf_name, const std::string& coupling = "");

struct FitSection {
  coupling::FitRecord fit;
  Figure figure;
};

// What `drumseg select` chose and why (empty when the fits were made one by one).
struct Choice {
  std::string model, reason;
};

// The fits (figures and parameters), their ranking by AIC with the held-out error and the
// selection's choice, the prediction (figure and law) and the particle-vs-continuum table; each
// only when present.
std::string coupling_markdown(const std::vector<FitSection>& fits, const Choice& choice,
                              const std::vector<PredictedCount>& predictions, const Figure& prediction_figure,
                              const std::optional<coupling::CompareTable>& table);

}  // namespace drumseg::apps
