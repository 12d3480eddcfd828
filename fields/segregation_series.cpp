#include "fields/segregation_series.hpp"

#include "fields/metrics.hpp"

namespace drumseg::fields {

SegregationSeries segregation_series(const SpaceTimeField& c) {
  SegregationSeries s;
  for (std::size_t i = 0; i < c.n_t(); ++i) {
    const Segregation frame = segregation(c.row(i));
    s.total.push_back(frame.total);
    s.left.push_back(frame.left);
    s.right.push_back(frame.right);
  }
  return s;
}

}  // namespace drumseg::fields
