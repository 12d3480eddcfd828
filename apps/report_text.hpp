// report.md: the figures of `drumseg report` and the numbers they show.
#pragma once

#include "fields/run_analysis.hpp"

#include <string>
#include <vector>

namespace drumseg::apps {

struct Figure {
  std::string file, title;
  bool drawn = true;
  std::string why_not;  // when not drawn
};

std::string report_markdown(const std::string& run_path, const fields::RunAnalysis& a, const std::vector<Figure>& figures,
                            const std::string& xdmf_name);

}  // namespace drumseg::apps
