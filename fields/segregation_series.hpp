// Delta_seg(t) and the partial functions of a space-time field, frame by frame (fields/metrics.hpp).
#pragma once

#include "fields/space_time.hpp"

#include <vector>

namespace drumseg::fields {

struct SegregationSeries {
  std::vector<double> total, left, right;  // one value per frame
};

SegregationSeries segregation_series(const SpaceTimeField& c);

}  // namespace drumseg::fields
