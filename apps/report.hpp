// `drumseg report` as a function, for the command and the demo.
#pragma once

#include <cmath>
#include <limits>
#include <string>

namespace drumseg::apps {

struct ReportOptions {
  std::string run, output;
  double origin = std::numeric_limits<double>::quiet_NaN();
  double from = -INFINITY, to = INFINITY;
  int surrogates = 199;
};

// PNG figures, report.md and the XDMF sidecar in options.output; the fit, ranking, prediction and
// comparison sections when the run file holds /fits or /predictions. Returns report.md's path.
std::string make_report(const ReportOptions& options);

}  // namespace drumseg::apps
