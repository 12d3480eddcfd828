// PNG figures drawn with PLplot (Debian's libplplot, pngcairo device).
#pragma once

#include "fields/h5.hpp"

#include <plplot/plstream.h>

#include <memory>
#include <string>

namespace drumseg::apps {

// Colour map 0 of every figure: black ink on white, then the two species and the wall.
enum Colour { background = 0, ink = 1, small_colour = 2, large_colour = 3, wall_colour = 4 };

// A PNG page of width x height pixels drawn by pngcairo with the colours above.
std::unique_ptr<plstream> open_png(const std::string& path, int width, int height);

// The drum's cross-section at the last snapshot of a run file: the plane z = l/2 cut through
// the grains, to scale, small and large in two colours.
void write_cross_section(const fields::h5::File& run, const std::string& png_path);

}  // namespace drumseg::apps
