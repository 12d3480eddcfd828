// PNG figures drawn with PLplot (Debian's libplplot, pngcairo device).
#pragma once

#include "fields/h5.hpp"

#include <string>

namespace drumseg::apps {

// The drum's cross-section at the last snapshot of a run file: the plane z = l/2 cut through
// the grains, to scale, small and large in two colours.
void write_cross_section(const fields::h5::File& run, const std::string& png_path);

}  // namespace drumseg::apps
